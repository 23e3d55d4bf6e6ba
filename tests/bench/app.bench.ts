// Browser benches of the page beyond the drop (driven by scripts/bench.mjs, which prints them):
//   - playback: main-thread work per display frame while a file plays — the main thread's CPU
//     time per display frame from a trace (the figure held to ≤ 8 ms: wall times on a loaded
//     machine also count the waits for a core), and as wall times the tick's script time and
//     the tick to the first task after the frame's rendering — and the measured
//     audio-to-picture offset: the audio at the speakers when a picture is on screen (the
//     next frame) minus the media time it was drawn for; the same with a 10-minute file
//     loaded (its views hold some 20 000 pulses and 10 minutes of frames); then, playing on, V8's
//     full garbage collections in 8 s and the growth of the page's Blink heap, which brings them;
//   - first load: time to interactive of the built app (vite preview) in a fresh context.
// Figures go next to LIPSURF_BENCH_OUT as playback-bench.json, playback-long-bench.json and
// load-bench.json.

import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { loadavg } from 'node:os';
import { expect, test, type Page } from '@playwright/test';
import { longStereoWav, mainThreadTasks, rendererMainThread, traced, viewsDrawn, type MainTask } from '../e2e/long-file-support.ts';

const PLAY_S = 4;
const LOADS = 7;

function quantile(values: number[], q: number): number {
  const s = values.filter(Number.isFinite).sort((a, b) => a - b);
  if (s.length === 0) return NaN;
  return s[Math.min(s.length - 1, Math.floor(q * (s.length - 1) + 0.5))]!;
}

/**
 * Main-thread CPU of each display frame: the frame's own task (rAF callbacks, style, layout,
 * paint) and every other task until the next frame's, in ms. The last, unfinished frame is left out.
 */
function cpuPerFrame(tasks: MainTask[]): number[] {
  const frames: number[] = [];
  let current = -1;
  for (const t of [...tasks].sort((a, b) => a.ts - b.ts)) {
    if (t.from.endsWith('ScheduledActionSendBeginMainFrame')) {
      if (current >= 0) frames.push(current);
      current = 0;
    }
    if (current >= 0) current += t.cpuMs;
  }
  return frames;
}

/** Seconds of playback after the frame figures in which V8's full collections are counted. */
const GC_WINDOW_S = 8;

/**
 * V8's full collections on the page's main thread during the next `GC_WINDOW_S` s (from a trace
 * of their own: the devtools.timeline category that holds them would add to the frames' CPU
 * figures), and how fast the page's Blink heap grew meanwhile. That heap is collected only by
 * full collections, one some 6 MB of growth after the last: a page that keeps it still has none.
 */
async function fullCollections(page: Page): Promise<{ count: number; heapGrowth_kb_s: number }> {
  const cdp = await page.context().newCDPSession(page);
  const before = (await cdp.send('Runtime.getHeapUsage')).embedderHeapUsedSize;
  const events = await traced(page, () => page.waitForTimeout(GC_WINDOW_S * 1000), ['devtools.timeline']);
  const after = (await cdp.send('Runtime.getHeapUsage')).embedderHeapUsedSize;
  await cdp.detach();
  const main = rendererMainThread(events);
  const count = events.filter((e) => e.name === 'MajorGC' && e.pid === main?.pid && e.tid === main?.tid).length;
  // A collection in the window frees some of the growth: then the figure is a lower bound.
  return { count, heapGrowth_kb_s: (after - before) / 1024 / GC_WINDOW_S };
}

/**
 * Drops `wav` on the page, waits until its views are drawn, plays `PLAY_S` seconds and
 * returns the per-frame figures (printed with `label`, written to `file` next to the output).
 */
async function playbackFigures(page: Page, wav: Buffer, label: string, file: string, output: string) {
  await page.route('**/__bench/play.wav', (route) => route.fulfill({ status: 200, contentType: 'audio/wav', body: wav }));
  await page.goto('/');
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 15_000 });
  await page.evaluate(async () => {
    const bytes = await (await fetch('/__bench/play.wav')).arrayBuffer();
    const dt = new DataTransfer();
    dt.items.add(new File([bytes], 'speech.wav', { type: 'audio/wav' }));
    document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  });
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done', { timeout: 60_000 });
  // The views of the file are painted before the clock starts.
  await expect.poll(() => page.evaluate(viewsDrawn), { timeout: 30_000 }).toBe(true);
  await page.waitForTimeout(1500);
  await page.evaluate(() => window.__lipsurf!.flow!.startFrameStats(4096));
  await page.getByRole('button', { name: 'Play' }).click();
  // The main thread's CPU time per display frame (every task from one frame's start to the
  // next), from a trace: unlike the wall times above it does not grow with the machine's load.
  const events = await traced(page, () => page.waitForTimeout(PLAY_S * 1000));
  const cpu = cpuPerFrame(mainThreadTasks(events)).slice(10);
  const s = await page.evaluate(() => {
    const st = window.__lipsurf!.flow!.frameStats()!;
    const n = Math.min(st.count, st.workMs.length);
    return {
      frames: st.count,
      fps: window.__lipsurf!.flow!.timeline()!.fps,
      duration_s: window.__lipsurf!.flow!.timeline()!.duration_s,
      workMs: [...st.workMs.subarray(0, n)],
      frameMs: [...st.frameMs.subarray(0, n)],
      offsetS: [...st.offsetS.subarray(0, n)],
      frameLag: [...st.frameLag.subarray(0, n)],
    };
  });
  const gc = await fullCollections(page);
  await page.getByRole('button', { name: 'Pause' }).click();
  // The first frames after Play include starting the AudioContext; skip them.
  const skip = 10;
  const work = s.workMs.slice(skip);
  const frame = s.frameMs.slice(skip);
  const offsets = s.offsetS.slice(skip).filter(Number.isFinite).map((o) => o * 1000);
  const lags = s.frameLag.slice(skip, skip + offsets.length);
  const frameMs = 1000 / s.fps;
  const result = {
    input_s: s.duration_s,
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
    cpu_per_frame_ms: { max: Math.max(...cpu), p99: quantile(cpu, 0.99), median: quantile(cpu, 0.5), frames: cpu.length },
    full_gcs: gc.count,
    full_gc_window_s: GC_WINDOW_S,
    blink_heap_growth_kb_per_s: Number(gc.heapGrowth_kb_s.toFixed(1)),
    frames_behind: {
      same: lags.filter((l) => l === 0).length,
      one: lags.filter((l) => l === 1).length,
      more: lags.filter((l) => Math.abs(l) > 1).length,
    },
    load: loadavg().map((v) => Number(v.toFixed(2))),
  };
  console.log(
    `${label}: main-thread CPU per display frame max ${result.cpu_per_frame_ms.max.toFixed(2)} ms, p99 ${result.cpu_per_frame_ms.p99.toFixed(2)} ms, ` +
      `median ${result.cpu_per_frame_ms.median.toFixed(2)} ms over ${result.cpu_per_frame_ms.frames} frames (target ≤ 8 ms); ` +
      `then ${result.full_gcs} full garbage collections in ${GC_WINDOW_S} s more, the page's Blink heap growing ${result.blink_heap_growth_kb_per_s} KB/s; ` +
      `wall time of ${result.frames} display frames: tick script max ${result.work_ms.max.toFixed(2)} ms, p99 ${result.work_ms.p99.toFixed(2)} ms, ` +
      `tick to after-render max ${result.frame_ms.max.toFixed(2)} ms, p99 ${result.frame_ms.p99.toFixed(2)} ms; ` +
      `audio-to-picture offset median ${result.offset_ms.median.toFixed(1)} ms, p99 ${result.offset_ms.p99.toFixed(1)} ms, ` +
      `max ${result.offset_ms.max.toFixed(1)} ms (1 animation frame = ${frameMs.toFixed(1)} ms); ` +
      `picture vs audio frame: ${result.frames_behind.same} same, ${result.frames_behind.one} one behind, ${result.frames_behind.more} more; ` +
      `load average ${result.load.join(' ')}`,
  );
  writeFileSync(join(dirname(output), file), JSON.stringify(result, null, 2) + '\n');
  expect(result.frames).toBeGreaterThan(PLAY_S * 20);
}

test('playback: work per frame and audio-to-picture offset', async ({ page }) => {
  const input = process.env['LIPSURF_BENCH_WAV'];
  const output = process.env['LIPSURF_BENCH_OUT'];
  test.skip(!input || !output, 'run through `npm run bench`');
  test.setTimeout(90_000);
  await playbackFigures(page, readFileSync(input!), 'playback', 'playback-bench.json', output!);
});

test('playback with a 10-minute file loaded: work per frame', async ({ page }) => {
  const output = process.env['LIPSURF_BENCH_OUT'];
  test.skip(!output, 'run through `npm run bench`');
  test.setTimeout(120_000);
  await playbackFigures(page, longStereoWav(10), 'playback, 10-minute file', 'playback-long-bench.json', output!);
});

/** In the page: the time of the `lipsurf:interactive` mark, once it is made (NaN after `timeoutMs`). */
function interactiveMark(timeoutMs: number): Promise<number> {
  const NAME = 'lipsurf:interactive';
  return new Promise((resolve) => {
    const made = performance.getEntriesByName(NAME)[0];
    if (made) return resolve(made.startTime);
    const observer = new PerformanceObserver((list) => {
      const mark = list.getEntriesByName(NAME)[0];
      if (!mark) return;
      observer.disconnect();
      resolve(mark.startTime);
    });
    observer.observe({ type: 'mark' });
    setTimeout(() => resolve(NaN), timeoutMs);
  });
}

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
    // Waits inside the page for the mark: a locator here would inject Playwright's selector
    // engine into the page (some 20 ms of its main thread) while the page is still starting.
    const ms = await page.evaluate(interactiveMark, 15_000);
    expect(ms, 'the page did not become interactive within 15 s').toBeLessThan(15_000);
    await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle');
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
