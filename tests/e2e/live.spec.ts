// The Live page through the real microphone path (Chromium's fake capture device playing a
// fixture): /aa/ opens the mouth and the readout tracks the CLI's values for that fixture (the
// CLI on the very samples the page captured, through a CLI-trained model of the same voice);
// latency from a sample entering the worklet to the frame that shows it, and dropped quanta
// over a run (LIPSURF_LIVE_RUN_S seconds, 12 by default), are printed (the 5-minute run is
// tests/bench/live.bench.ts); permission denied, no microphone and a device unplugged
// mid-session (its audio service killed) give a message and a Retry, and the rest of the page
// keeps working; "Record take" hands a take to the Animate page.

import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { cpus, loadavg, tmpdir } from 'node:os';
import { join } from 'node:path';
import { expect, test } from '@playwright/test';
import {
  cli,
  hasAudioInput,
  launchWithMic,
  launchWithoutMic,
  openPage,
  profileDir,
  SOUNDS,
  soundFixture,
  unplugMicrophone,
  writeTemp,
} from './voice-support.ts';

const RUN_S = Number(process.env['LIPSURF_LIVE_RUN_S'] || 12);

function median(v: number[]): number {
  const s = [...v].sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)]!;
}

test('live /aa/: the mouth opens, tracks the CLI, and the latency and dropped quanta are measured', async ({ baseURL }) => {
  test.setTimeout(60_000 + RUN_S * 1000);
  const profile = profileDir();
  const work = mkdtempSync(join(tmpdir(), 'lipsurf-live-'));
  const wav = soundFixture('aa');
  const context = await launchWithMic(profile.dir, baseURL!, wav);
  try {
    // A speaker model of the fixture voice made by the CLI (no speaker adaptation, so the live
    // values and the CLI's depend on the pulses alone), saved through the store.
    const model = join(work, 'voice.json');
    cli(['train', '--quiet', '--name', 'Fixture voice', '--out', model, ...SOUNDS.map(([s]) => `${s}=${soundFixture(s)}`)]);
    const setup = await openPage(context, '/train.html');
    await setup.evaluate((json) => window.__lipsurfModels!.save('Fixture voice', json), readFileSync(model, 'utf8'));
    const page = await openPage(context, '/live.html');
    const app = page.locator('#app');
    await page.getByLabel('Model').selectOption({ label: 'Fixture voice' });
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(app).toHaveAttribute('data-mic', 'on');
    await expect
      .poll(async () => Number(await page.locator('#readout').getAttribute('data-jaw')), { timeout: 10_000 })
      .toBeGreaterThan(0.3);
    await page.waitForTimeout(RUN_S * 1000);
    const { latency, frames, dropped } = await page.evaluate(() => ({
      latency: window.__lipsurfLive!.latencySummary(),
      frames: window.__lipsurfLive!.frameIntervals_ms(),
      dropped: window.__lipsurfLive!.dropped(),
    }));
    const frame = median(frames);
    console.log(
      `live latency sample→drawn frame: median ${latency.median_ms.toFixed(1)} ms, 95 % ${latency.p95_ms.toFixed(1)} ms, ` +
        `max ${latency.max_ms.toFixed(1)} ms over ${latency.count} pulses; display frame ${frame.toFixed(1)} ms ` +
        `(headless Chromium, fake capture device, load ${loadavg()[0]!.toFixed(1)} on ${cpus().length} cores)`,
    );
    console.log(
      `dropped quanta: ${dropped.dropped} of ${dropped.quanta} in a ${RUN_S} s run ` +
        `(${dropped.skipped} missed by the audio thread, ${dropped.overwritten} overwritten before the worker read them; ` +
        `worklet ring backlog at most ${dropped.maxBacklog} of ${dropped.ringQuanta} quanta)`,
    );
    expect(latency.count).toBeGreaterThan(50);
    // The worker reading the ring in time is ours (the audio thread missing deadlines on a
    // loaded machine is the browser's): the 10 s ring must never have filled.
    expect(dropped.overwritten).toBe(0);
    await expect(page.getByTestId('latency')).toContainText('median');

    // Record a take; while it records, the live values; then the CLI on the very samples taken.
    await page.getByRole('button', { name: 'Record take' }).click();
    await expect(app).toHaveAttribute('data-record', 'recording');
    const from_s = await page.evaluate(() => window.__lipsurfLive!.history().at(-1)?.t_s ?? 0);
    await page.waitForTimeout(2500);
    const history = (await page.evaluate(() => window.__lipsurfLive!.history())).filter((h) => h.t_s > from_s);
    await page.getByRole('button', { name: 'Stop recording' }).click();
    await page.waitForURL(/index\.html#take=/, { timeout: 10_000 });
    const id = decodeURIComponent(new URL(page.url()).hash.replace('#take=', ''));
    const takeBase64 = await page.evaluate(
      (id) =>
        new Promise<string>((resolve) => {
          const open = indexedDB.open('lipsurf-takes');
          open.onsuccess = () => {
            const r = open.result.transaction('takes').objectStore('takes').get(id);
            r.onsuccess = () => {
              const u8 = new Uint8Array((r.result as { wav: ArrayBuffer }).wav);
              let s = '';
              for (let i = 0; i < u8.length; i += 0x8000) s += String.fromCharCode(...u8.subarray(i, i + 0x8000));
              resolve(btoa(s));
            };
          };
        }),
      id,
    );
    const take = writeTemp(work, 'take.wav', Buffer.from(takeBase64, 'base64'));
    const doc = JSON.parse(cli(['analyze', take, '--model', model])) as { duration_s: number; pulses: { jaw: number; flare: number; edges: number; corners: number }[] };
    expect(doc.duration_s).toBeGreaterThan(2);
    expect(history.length).toBeGreaterThan(50);
    for (const [i, p] of (['jaw', 'flare', 'edges', 'corners'] as const).entries()) {
      const raw = median(history.map((h) => h.raw[i]!));
      const smoothed = median(history.map((h) => h.smoothed[i]!));
      const file = median(doc.pulses.map((q) => q[p]));
      console.log(`live ${p}: per pulse ${raw.toFixed(3)}, smoothed ${smoothed.toFixed(3)}; CLI on the take ${file.toFixed(3)}`);
      // Same samples, but live they are analysed through a sliding 0.3 s window, and a busy
      // machine makes the fake device glitch (dropped quanta, which leave clicks in the take
      // the CLI reads): medians agree to ~0.02 on a quiet machine, to ~0.05 on a loaded one,
      // and once 0.09 (jaw, 25 quanta dropped in 12 s) beside a parallel build.
      expect(Math.abs(raw - file)).toBeLessThan(0.12);
      expect(Math.abs(smoothed - file)).toBeLessThan(0.12);
    }
    expect(median(history.map((h) => h.smoothed[0]!))).toBeGreaterThan(0.3);
  } finally {
    await context.close();
    profile.remove();
    rmSync(work, { recursive: true, force: true });
  }
});

test('the microphone is asked for only on a click, its tracks stop on leaving; unplugged mid-session: a message and a Retry', async ({ baseURL }) => {
  const profile = profileDir();
  const context = await launchWithMic(profile.dir, baseURL!, soundFixture('aa'));
  try {
    await context.addInitScript(() => {
      const w = window as unknown as { __asks: number };
      w.__asks = 0;
      const real = navigator.mediaDevices.getUserMedia.bind(navigator.mediaDevices);
      navigator.mediaDevices.getUserMedia = (c) => {
        w.__asks++;
        return real(c);
      };
    });
    const page = await openPage(context, '/live.html');
    const app = page.locator('#app');
    const asks = () => page.evaluate(() => (window as unknown as { __asks: number }).__asks);
    await page.waitForTimeout(300);
    expect(await asks()).toBe(0);
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(app).toHaveAttribute('data-mic', 'on');
    expect(await asks()).toBe(1);
    await page.getByRole('button', { name: 'Stop microphone' }).click();
    await expect.poll(() => page.evaluate(() => window.__lipsurfLive!.trackStates())).toEqual(['ended']);
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(app).toHaveAttribute('data-mic', 'on');
    await page.evaluate(() => window.dispatchEvent(new PageTransitionEvent('pagehide')));
    await expect.poll(() => page.evaluate(() => window.__lipsurfLive!.trackStates())).toEqual(['ended']);
    await page.reload();
    await expect(app).toHaveAttribute('data-state', 'idle', { timeout: 20_000 });
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(app).toHaveAttribute('data-mic', 'on');
    await expect
      .poll(async () => Number(await page.locator('#readout').getAttribute('data-jaw')), { timeout: 10_000 })
      .toBeGreaterThan(0.2);
    // Unplugged from outside the page: the browser's audio service dies, the track ends.
    unplugMicrophone(profile.dir);
    await expect(page.getByRole('alert')).toContainText('The microphone was disconnected');
    await expect(app).toHaveAttribute('data-mic', 'unplugged');
    expect(await page.evaluate(() => window.__lipsurfLive!.trackStates())).toEqual(['ended']);
    await expect(page.getByRole('button', { name: 'Stop microphone' })).toBeDisabled();
    // Nothing else broke: the model list and the plane still answer.
    await page.getByLabel('Model').selectOption('builtin');
    await expect(page.getByRole('button', { name: 'Start microphone' })).toBeEnabled();
    await page.getByRole('button', { name: 'Retry' }).click();
    await expect(app).toHaveAttribute('data-mic', 'on');
    await expect
      .poll(async () => Number(await page.locator('#readout').getAttribute('data-jaw')), { timeout: 10_000 })
      .toBeGreaterThan(0.2);
  } finally {
    await context.close();
    profile.remove();
  }
});

test('permission denied: a clear message and a Retry, nothing else breaks', async ({ baseURL }) => {
  const profile = profileDir();
  const context = await launchWithMic(profile.dir, baseURL!, soundFixture('aa'), false);
  try {
    const page = await openPage(context, '/live.html');
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(page.getByRole('alert')).toContainText('Microphone access was denied');
    await expect(page.getByRole('button', { name: 'Retry' })).toBeVisible();
    await expect(page.locator('#app')).toHaveAttribute('data-mic', 'denied');
    // The rest of the page still works: the model list and the plane.
    await expect(page.getByLabel('Model')).toBeEnabled();
    await expect(page.getByRole('button', { name: 'Start microphone' })).toBeEnabled();
    await page.getByRole('button', { name: 'Retry' }).click();
    await expect(page.getByRole('alert')).toContainText('Microphone access was denied');
  } finally {
    await context.close();
    profile.remove();
  }
});

test('no microphone: a clear message and a Retry, nothing else breaks', async ({ baseURL }) => {
  const profile = profileDir();
  const context = await launchWithoutMic(profile.dir, baseURL!);
  try {
    const page = await openPage(context, '/live.html');
    test.skip(await hasAudioInput(page), 'this machine has a capture device, so "no microphone" cannot be shown here');
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(page.getByRole('alert')).toContainText('No microphone was found');
    await expect(page.locator('#app')).toHaveAttribute('data-mic', 'none');
    await expect(page.getByRole('button', { name: 'Retry' })).toBeVisible();
    await expect(page.getByRole('button', { name: 'Stop microphone' })).toBeDisabled();
    await page.getByLabel('Model').selectOption('builtin');
    await expect(page.getByRole('button', { name: 'Start microphone' })).toBeEnabled();
    await page.getByRole('button', { name: 'Retry' }).click();
    await expect(page.locator('#app')).toHaveAttribute('data-mic', 'none');
    await expect(page.getByRole('alert')).toContainText('No microphone was found');
  } finally {
    await context.close();
    profile.remove();
  }
});
