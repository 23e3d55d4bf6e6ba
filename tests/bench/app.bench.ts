// Browser benches of the page beyond the drop (driven by scripts/bench.mjs, which prints them):
//   - playback: main-thread work per animation frame while a file plays (the tick's script
//     time, and the tick to the first task after the frame's rendering), and the measured
//     audio-to-picture offset: the audio at the speakers when a picture is on screen (the
//     next frame) minus the media time it was drawn for;
//   - first load: time to interactive of the built app (vite preview) in a fresh context.
// Figures go next to LIPSURF_BENCH_OUT as playback-bench.json and load-bench.json.

import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { expect, test } from '@playwright/test';

const PLAY_S = 4;
const LOADS = 7;

function quantile(values: number[], q: number): number {
  const s = values.filter(Number.isFinite).sort((a, b) => a - b);
  if (s.length === 0) return NaN;
  return s[Math.min(s.length - 1, Math.floor(q * (s.length - 1) + 0.5))]!;
}

test('playback: work per frame and audio-to-picture offset', async ({ page }) => {
  const input = process.env['LIPSURF_BENCH_WAV'];
  const output = process.env['LIPSURF_BENCH_OUT'];
  test.skip(!input || !output, 'run through `npm run bench`');
  test.setTimeout(60_000);
  const wav = readFileSync(input!);
  await page.route('**/__bench/play.wav', (route) => route.fulfill({ status: 200, contentType: 'audio/wav', body: wav }));
  await page.goto('/');
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 15_000 });
  await page.evaluate(async () => {
    const bytes = await (await fetch('/__bench/play.wav')).arrayBuffer();
    const dt = new DataTransfer();
    dt.items.add(new File([bytes], 'speech.wav', { type: 'audio/wav' }));
    document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  });
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done', { timeout: 30_000 });
  await page.waitForTimeout(1500); // the views of the file are painted before the clock starts
  await page.evaluate(() => window.__lipsurf!.flow!.startFrameStats(4096));
  await page.getByRole('button', { name: 'Play' }).click();
  await page.waitForTimeout(PLAY_S * 1000);
  const s = await page.evaluate(() => {
    const st = window.__lipsurf!.flow!.frameStats()!;
    const n = Math.min(st.count, st.workMs.length);
    return {
      frames: st.count,
      fps: window.__lipsurf!.flow!.timeline()!.fps,
      workMs: [...st.workMs.subarray(0, n)],
      frameMs: [...st.frameMs.subarray(0, n)],
      offsetS: [...st.offsetS.subarray(0, n)],
      frameLag: [...st.frameLag.subarray(0, n)],
    };
  });
  await page.getByRole('button', { name: 'Pause' }).click();
  // The first frames after Play include starting the AudioContext; skip them.
  const skip = 10;
  const work = s.workMs.slice(skip);
  const frame = s.frameMs.slice(skip);
  const offsets = s.offsetS.slice(skip).filter(Number.isFinite).map((o) => o * 1000);
  const lags = s.frameLag.slice(skip, skip + offsets.length);
  const frameMs = 1000 / s.fps;
  const result = {
    frames: s.frames - skip,
    animation_fps: s.fps,
    work_ms: { max: Math.max(...work), p99: quantile(work, 0.99), median: quantile(work, 0.5) },
    frame_ms: { max: Math.max(...frame.filter(Number.isFinite)), p99: quantile(frame, 0.99), median: quantile(frame, 0.5) },
    offset_ms: {
      max: Math.max(...offsets.map(Math.abs)),
      p99: quantile(offsets.map(Math.abs), 0.99),
      median: quantile(offsets, 0.5),
    },
    animation_frame_ms: frameMs,
    frames_behind: {
      same: lags.filter((l) => l === 0).length,
      one: lags.filter((l) => l === 1).length,
      more: lags.filter((l) => Math.abs(l) > 1).length,
    },
  };
  console.log(
    `playback: ${result.frames} display frames; tick script max ${result.work_ms.max.toFixed(2)} ms, p99 ${result.work_ms.p99.toFixed(2)} ms ` +
      `(target ≤ 8 ms); tick to after-render max ${result.frame_ms.max.toFixed(2)} ms, p99 ${result.frame_ms.p99.toFixed(2)} ms; ` +
      `audio-to-picture offset median ${result.offset_ms.median.toFixed(1)} ms, p99 ${result.offset_ms.p99.toFixed(1)} ms, ` +
      `max ${result.offset_ms.max.toFixed(1)} ms (1 animation frame = ${frameMs.toFixed(1)} ms); ` +
      `picture vs audio frame: ${result.frames_behind.same} same, ${result.frames_behind.one} one behind, ${result.frames_behind.more} more`,
  );
  writeFileSync(join(dirname(output!), 'playback-bench.json'), JSON.stringify(result, null, 2) + '\n');
  expect(result.frames).toBeGreaterThan(PLAY_S * 20);
});

test('first load: time to interactive', async ({ browser, baseURL }) => {
  const output = process.env['LIPSURF_BENCH_OUT'];
  test.skip(!output, 'run through `npm run bench`');
  const tti: number[] = [];
  const assets = new Set<string>();
  for (let i = 0; i < LOADS + 1; i++) {
    // A fresh context each time: an empty HTTP cache, as a first visit.
    const context = await browser.newContext();
    // What a first visit fetches, the worker's requests included (bench.mjs sizes these files).
    context.on('request', (r) => {
      const url = new URL(r.url());
      if (url.origin === new URL(baseURL!).origin) assets.add(url.pathname);
    });
    const page = await context.newPage();
    await page.goto(baseURL!);
    await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 15_000 });
    const ms = await page.evaluate(() => performance.getEntriesByName('lipsurf:interactive')[0]?.startTime ?? NaN);
    await context.close();
    if (i > 0) tti.push(ms); // the first load warms the server's own caches
  }
  const result = {
    loads: tti.length,
    tti_ms: quantile(tti, 0.5),
    best_tti_ms: Math.min(...tti),
    all_ms: tti,
    assets: [...assets].sort(),
  };
  console.log(
    `first load: time to interactive median ${result.tti_ms.toFixed(0)} ms, best ${result.best_tti_ms.toFixed(0)} ms (target ≤ 500 ms), ${result.loads} cold loads`,
  );
  writeFileSync(join(dirname(output!), 'load-bench.json'), JSON.stringify(result, null, 2) + '\n');
});
