// Playback: a dropped file plays through WebAudio and the mouth follows the audio clock.

import { expect, test } from '@playwright/test';
import { ARCTIC, openApp } from './support.ts';
import { dropFile, frameValues, parseReadout, settled, shownTimeline, guardThePage } from './drop-helpers.ts';

guardThePage();

test('the readout follows the AudioContext clock during playback (sync)', async ({ page }) => {
  await openApp(page);
  await dropFile(page, ARCTIC);
  await settled(page);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  const timeline = await shownTimeline(page);
  expect(timeline.duration_s).toBeCloseTo(4, 2);
  const frame_s = 1 / timeline.fps;

  await page.getByRole('button', { name: 'Play' }).click();
  await expect(page.getByRole('button', { name: 'Pause' })).toBeEnabled();

  const samples = [];
  for (let i = 0; i < 8; i++) {
    await page.waitForTimeout(120);
    // Sampled in an animation frame callback, after the page's own: the readout is the one
    // painted in this frame, and the clock is read at the same moment.
    const s = await page.evaluate(
      () =>
        new Promise<{
          text: string;
          anchor: { ctxStart_s: number; offset_s: number; rate: number } | null;
          contextTime: number;
          performanceTime: number;
          perfNow: number;
          computedAtMs: number;
          currentTime: number;
          latency_s: number;
        }>((resolve) =>
          requestAnimationFrame(() => {
            const flow = window.__lipsurf!.flow!;
            const ctx = flow.context()!;
            const ts = ctx.getOutputTimestamp();
            resolve({
              text: document.querySelector<HTMLOutputElement>('output[aria-label="Mouth parameters"]')!.value,
              computedAtMs: Number(document.querySelector<HTMLOutputElement>('#readout')!.dataset['computedAtMs']),
              anchor: flow.anchor(),
              contextTime: ts.contextTime ?? 0,
              performanceTime: ts.performanceTime ?? 0,
              perfNow: performance.now(),
              currentTime: ctx.currentTime,
              latency_s: (ctx.outputLatency || 0) + (ctx.baseLatency || 0),
            });
          }),
        ),
    );
    samples.push(s);
  }
  let checked = 0;
  let moving = 0;
  let previous = -1;
  for (const s of samples) {
    if (!s.anchor) continue; // playback ended
    const shown = parseReadout(s.text);
    // The context time at the speakers when the page read its clock for this readout (other
    // views paint in the same frame, so that is a few ms before the sample), from the
    // AudioContext's own output timestamp.
    expect(s.perfNow - s.computedAtMs).toBeGreaterThanOrEqual(0);
    expect(s.perfNow - s.computedAtMs, 'the readout is from this frame').toBeLessThan(250);
    const ctxOut =
      s.contextTime > 0 && s.performanceTime > 0
        ? s.contextTime + (s.computedAtMs - s.performanceTime) / 1000
        : s.currentTime - s.latency_s - (s.perfNow - s.computedAtMs) / 1000;
    const media = Math.min(timeline.duration_s, s.anchor.offset_s + (ctxOut - s.anchor.ctxStart_s) * s.anchor.rate);
    expect(Math.abs(shown.t_s - media), `readout ${s.text} vs audio clock ${media}`).toBeLessThanOrEqual(frame_s);
    // What reaches the speakers is never ahead of what the context is rendering.
    expect(shown.t_s).toBeLessThanOrEqual(s.anchor.offset_s + (s.currentTime - s.anchor.ctxStart_s) + frame_s);
    // Each value is the timeline frame of the audio clock's time, within one frame.
    const k = Math.floor(media * timeline.fps + 1e-9);
    const near = [k - 1, k, k + 1].filter((j) => j >= 0 && j < timeline.jaw.length).map((j) => frameValues(timeline, j));
    const values = { jaw: shown.jaw, flare: shown.flare, edges: shown.edges, corners: shown.corners };
    expect(near, `readout ${s.text} at audio time ${media.toFixed(3)} s`).toContainEqual(values);
    expect(shown.t_s).toBeGreaterThan(previous);
    previous = shown.t_s;
    if (shown.jaw > 0.05) moving++;
    checked++;
  }
  expect(checked).toBeGreaterThanOrEqual(6);
  expect(moving, 'the mouth opened during speech').toBeGreaterThan(0);

  await page.getByRole('button', { name: 'Pause' }).click();
  await expect(page.getByRole('button', { name: 'Play' })).toBeEnabled();
  // While playing, each picture shows the audio of one display frame ahead; the first frame
  // drawn after the pause shows where the audio stopped, up to that lead earlier.
  await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
  const paused = parseReadout((await page.locator('#readout').textContent()) ?? '');
  await page.waitForTimeout(200);
  const later = parseReadout(await page.locator('#readout').textContent() ?? '');
  expect(later.t_s).toBeCloseTo(paused.t_s, 2);
});

test('the mouth canvas differs between silence and an open vowel', async ({ page }) => {
  await openApp(page);
  await dropFile(page, ARCTIC);
  await settled(page);
  const mouth = page.getByRole('img', { name: 'Mouth' });
  await expect(mouth).toBeVisible();
  await page.getByRole('button', { name: 'Play' }).click();
  /** Readout and the mouth's pixel statistics in one animation frame. */
  const sample = () =>
    page.evaluate(
      () =>
        new Promise<{ text: string; dark: number; mean: number }>((resolve) =>
          requestAnimationFrame(() => {
            const canvas = document.querySelector<HTMLCanvasElement>('canvas[aria-label="Mouth"]')!;
            const { data } = canvas.getContext('2d')!.getImageData(0, 0, canvas.width, canvas.height);
            let dark = 0;
            let sum = 0;
            for (let i = 0; i < data.length; i += 4) {
              const l = (data[i]! + data[i + 1]! + data[i + 2]!) / 3;
              sum += l;
              if (l < 90) dark++;
            }
            const text = document.querySelector<HTMLOutputElement>('output[aria-label="Mouth parameters"]')!.value;
            resolve({ text, dark, mean: sum / (data.length / 4) });
          }),
        ),
    );
  let closed: { dark: number; mean: number } | null = null;
  let open: { dark: number; mean: number; jaw: number } | null = null;
  const deadline = Date.now() + 6000;
  while (Date.now() < deadline && !(closed && open)) {
    const s = await sample();
    const r = parseReadout(s.text);
    if (r.jaw === 0 && !closed) closed = s;
    if (r.jaw > 0.3 && (!open || r.jaw > open.jaw)) open = { ...s, jaw: r.jaw };
    await page.waitForTimeout(30);
  }
  expect(closed, 'a silent frame was shown').not.toBeNull();
  expect(open, 'an open vowel was shown').not.toBeNull();
  // The open mouth shows its dark inside; the closed one almost none.
  expect(open!.dark).toBeGreaterThan(closed!.dark + 500);
  expect(Math.abs(open!.mean - closed!.mean)).toBeGreaterThan(2);
});
