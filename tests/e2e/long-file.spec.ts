// A 10-minute file is analysed without blocking the page: no main-thread task over 50 ms
// from the drop until the views of the file are drawn. A 3-minute mono file is read by the
// worker in slices (protocol.ts: STREAM_MIN_S) and gives the pulses of the whole read.
//
// A task's length is its main-thread CPU time, read from a Chromium trace (the thread time of
// each top-level task of the renderer's main thread). On these shared 2-core machines a task's
// wall time also holds the time the thread waited for a core: at a load average of 10 a task
// of 3 ms CPU can last 60 ms, so wall time measures the neighbours, not the page. The browser's
// Long Tasks API (wall time) is reported beside it, with the load average; on an idle machine
// the two agree.

import { loadavg } from 'node:os';
import { expect, test, type Page } from '@playwright/test';
import { longStereoWav, mainThreadTasks, traced, viewsDrawn } from './long-file-support.ts';
import { openApp, wavHeader } from './support.ts';
import { guardThePage, settled } from './drop-helpers.ts';

guardThePage();

const MINUTES = 10;
/** Past STREAM_MIN_S (2 minutes): the worker keeps the Blob and reads it in slices. */
const SLICED_MINUTES = 3;

/** Past the core's 20 minutes analysed whole: two passes over the file. */
const TWO_PASS_MINUTES = 21;

/** The left channel of `longStereoWav`, every `step`-th sample: a mono 16-bit WAV at 16 kHz / `step`. */
function longMonoWav(minutes: number, step = 1): Buffer {
  const stereo = longStereoWav(minutes);
  const frames = Math.floor((stereo.length - 44) / 4 / step);
  const out = Buffer.alloc(44 + frames * 2);
  wavHeader(16_000 / step, frames * 2).copy(out);
  for (let i = 0; i < frames; i++) out.writeInt16LE(stereo.readInt16LE(44 + 4 * step * i), 44 + 2 * i);
  return out;
}

/**
 * In the page: the analysis (default settings) of the WAV file at `url` from its bytes as a
 * Blob (read by the worker in slices, as a dropped file is) and as an ArrayBuffer (never
 * sliced: read whole), as plain arrays.
 */
async function slicedAndWhole(page: Page, url: string) {
  return page.evaluate(async (url) => {
    const bytes = await (await fetch(url)).arrayBuffer();
    const hook = window.__lipsurf!;
    const columns = (a: { duration_s: number; pulses: { t_s: Float64Array; period_s: Float64Array; mean_khz: Float64Array } }) => ({
      duration_s: a.duration_s,
      t_s: [...a.pulses.t_s],
      period_s: [...a.pulses.period_s],
      mean_khz: [...a.pulses.mean_khz],
    });
    const inSlices = columns((await hook.analyzeWav(new Blob([bytes]) as unknown as ArrayBuffer)).analysis);
    const whole = columns((await hook.analyzeWav(bytes)).analysis);
    return { inSlices, whole };
  }, url);
}

test('a 10-minute stereo file is analysed with no task over 50 ms on the main thread', async ({ page }) => {
  test.setTimeout(90_000);
  const wav = longStereoWav(MINUTES);
  await page.route('**/__long/input.wav', (route) => route.fulfill({ status: 200, contentType: 'audio/wav', body: wav }));
  await page.addInitScript(() => {
    const w = window as unknown as { __longTasks: { start: number; duration: number }[] };
    w.__longTasks = [];
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) w.__longTasks.push({ start: e.startTime, duration: e.duration });
    }).observe({ type: 'longtask', buffered: true });
  });
  await openApp(page);
  // The bytes are fetched and wrapped in a File before the clock starts, as a dragged file would be.
  await page.evaluate(async () => {
    const bytes = await (await fetch('/__long/input.wav')).arrayBuffer();
    const dt = new DataTransfer();
    dt.items.add(new File([bytes], 'ten-minutes.wav', { type: 'audio/wav' }));
    (window as unknown as { __longDrop: DataTransfer }).__longDrop = dt;
  });
  await page.waitForTimeout(200); // let the fetch's own work finish
  const loadBefore = loadavg()[0]!;
  let dropAt = 0;
  const events = await traced(page, async () => {
    dropAt = await page.evaluate(() => {
      const dt = (window as unknown as { __longDrop: DataTransfer }).__longDrop;
      const at = performance.now();
      document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
      return at;
    });
    await settled(page);
    await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
    await expect(page.locator('#result-duration')).toHaveText(`${(MINUTES * 60).toFixed(3)} s at 16000 Hz`);
    // The views of the file follow the analysis: wait until the track is on the moment plane
    // and the waveform in the timeline, then for any repaint still queued.
    await expect
      .poll(() => page.evaluate(viewsDrawn), { timeout: 30_000 })
      .toBe(true);
    await page.waitForTimeout(1000);
  });
  const tasks = mainThreadTasks(events, 'lipsurf:drop');
  const longByCpu = tasks.filter((t) => t.cpuMs > 50);
  const worstCpu = tasks.reduce((m, t) => (t.cpuMs > m.cpuMs ? t : m));
  const worstWall = tasks.reduce((m, t) => (t.wallMs > m.wallMs ? t : m));
  const apiLong = await page.evaluate(
    (from) => (window as unknown as { __longTasks: { start: number; duration: number }[] }).__longTasks.filter((t) => t.start >= from),
    dropAt,
  );
  const load = `load average ${loadBefore.toFixed(2)} → ${loadavg()[0]!.toFixed(2)}`;
  const summary =
    `${tasks.length} main-thread tasks; most CPU ${worstCpu.cpuMs.toFixed(1)} ms (wall ${worstCpu.wallMs.toFixed(1)} ms, ${worstCpu.from}); ` +
    `longest wall ${worstWall.wallMs.toFixed(1)} ms (CPU ${worstWall.cpuMs.toFixed(1)} ms); ` +
    `Long Tasks API: ${apiLong.length} over 50 ms, longest ${Math.max(0, ...apiLong.map((t) => t.duration)).toFixed(0)} ms; ${load}`;
  test.info().annotations.push({ type: 'main thread', description: summary });
  console.log(`10-minute file: ${summary}`);
  expect(longByCpu, `tasks over 50 ms of main-thread CPU after the drop: ${JSON.stringify(longByCpu)}`).toEqual([]);
});

test('a 3-minute mono file is read by the worker in slices and gives the pulses of the whole read', async ({ page }) => {
  test.setTimeout(60_000);
  const wav = longMonoWav(SLICED_MINUTES);
  await page.route('**/__long/mono.wav', (route) => route.fulfill({ status: 200, contentType: 'audio/wav', body: wav }));
  await openApp(page);
  await page.evaluate(async () => {
    const bytes = await (await fetch('/__long/mono.wav')).arrayBuffer();
    const dt = new DataTransfer();
    dt.items.add(new File([bytes], 'three-minutes.wav', { type: 'audio/wav' }));
    document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  });
  await settled(page);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await expect(page.locator('#result-duration')).toHaveText(`${(SLICED_MINUTES * 60).toFixed(3)} s at 16000 Hz`);
  const sliced = await page.evaluate(() => {
    const last = window.__lipsurf!.last!;
    return { source: last.source, samples: last.samples, pulses: last.analysis.pulses.t_s.length };
  });
  // The core's reading, but no samples sent back (a mono file read whole sends them for
  // playback): the worker read it in slices, and the page decoded the playback audio itself.
  expect(sliced.source).toBe('wav-reader');
  expect(sliced.samples).toBeNull();
  expect(sliced.pulses).toBeGreaterThan(1000);
  await expect(page.getByRole('button', { name: 'Play' })).toBeEnabled();
  // The waveform comes from the worker's slices too.
  await expect.poll(() => page.evaluate(viewsDrawn), { timeout: 20_000 }).toBe(true);
  // An export needs the full module: the worker moves to it and analyses the Blob again.
  const download = page.waitForEvent('download');
  await page.getByLabel('Export format').selectOption('rhubarb-tsv');
  await page.getByRole('button', { name: 'Export' }).click();
  expect((await download).suggestedFilename()).toBe('three-minutes.tsv');
  await expect(page.locator('#export-status')).toHaveText(/^Exported/);

  // The default settings' analysis (the CLI's) of the bytes read in slices and read whole:
  // the same pulses, to the last bit.
  const both = await slicedAndWhole(page, '/__long/mono.wav');
  expect(both.whole.duration_s).toBe(SLICED_MINUTES * 60);
  expect(both.whole.t_s.length).toBeGreaterThan(1000);
  expect(both.inSlices).toEqual(both.whole);
});

test('a 21-minute file read in slices twice (two passes of the core) gives the pulses of the whole read', async ({ page }) => {
  test.setTimeout(60_000);
  const wav = longMonoWav(TWO_PASS_MINUTES, 2);
  await page.route('**/__long/two-pass.wav', (route) => route.fulfill({ status: 200, contentType: 'audio/wav', body: wav }));
  await openApp(page);
  const both = await slicedAndWhole(page, '/__long/two-pass.wav');
  expect(both.whole.duration_s).toBe(TWO_PASS_MINUTES * 60);
  expect(both.whole.t_s.length).toBeGreaterThan(10_000);
  expect(both.inSlices).toEqual(both.whole);
});
