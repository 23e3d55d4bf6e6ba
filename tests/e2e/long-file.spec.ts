// A 10-minute file is analysed without blocking the page: no main-thread task over 50 ms
// from the drop until the views of the file are drawn.
//
// A task's length is its main-thread CPU time, read from a Chromium trace (the thread time of
// each top-level task of the renderer's main thread). On these shared 2-core machines a task's
// wall time also holds the time the thread waited for a core: at a load average of 10 a task
// of 3 ms CPU can last 60 ms, so wall time measures the neighbours, not the page. The browser's
// Long Tasks API (wall time) is reported beside it, with the load average; on an idle machine
// the two agree.

import { loadavg } from 'node:os';
import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { ARCTIC, openApp } from './support.ts';
import { guardThePage, settled } from './drop-helpers.ts';

guardThePage();

const MINUTES = 10;

/**
 * The arctic clip (4 s, 16 kHz) played back to back at speeds from 0.97 to 1.03 (linear
 * interpolation), so every repeat has its own pulses and moments, to `minutes` as a stereo
 * 16-bit WAV (right is the left at half level).
 */
function longStereoWav(minutes: number): Buffer {
  const clip = readFileSync(ARCTIC).subarray(44);
  const clipFrames = clip.length / 2;
  const frames = 16_000 * 60 * minutes;
  const out = Buffer.alloc(44 + frames * 4);
  out.write('RIFF', 0, 'latin1');
  out.writeUInt32LE(36 + frames * 4, 4);
  out.write('WAVEfmt ', 8, 'latin1');
  out.writeUInt32LE(16, 16);
  out.writeUInt16LE(1, 20);
  out.writeUInt16LE(2, 22);
  out.writeUInt32LE(16_000, 24);
  out.writeUInt32LE(16_000 * 4, 28);
  out.writeUInt16LE(4, 32);
  out.writeUInt16LE(16, 34);
  out.write('data', 36, 'latin1');
  out.writeUInt32LE(frames * 4, 40);
  let repeat = 0;
  let pos = 0;
  for (let i = 0; i < frames; i++) {
    const speed = 1 + 0.003 * ((repeat % 21) - 10);
    const j = Math.floor(pos);
    const a = clip.readInt16LE(2 * j);
    const b = j + 1 < clipFrames ? clip.readInt16LE(2 * (j + 1)) : 0;
    const v = Math.round(a + (b - a) * (pos - j));
    out.writeInt16LE(v, 44 + 4 * i);
    out.writeInt16LE(v >> 1, 44 + 4 * i + 2);
    pos += speed;
    if (pos >= clipFrames - 1) {
      pos = 0;
      repeat++;
    }
  }
  return out;
}

/**
 * In the page: the moment plane shows the file's track (its red-orange, as views.spec.ts
 * counts it) and the timeline a waveform (its slate ink across many columns).
 */
function viewsDrawn(): boolean {
  const count = (id: string, hit: (r: number, g: number, b: number) => boolean) => {
    const canvas = document.getElementById(id) as HTMLCanvasElement | null;
    const ctx = canvas?.getContext('2d');
    if (!canvas || !ctx || canvas.width === 0) return 0;
    const { data } = ctx.getImageData(0, 0, canvas.width, canvas.height);
    let n = 0;
    for (let i = 0; i < data.length; i += 4) if (hit(data[i]!, data[i + 1]!, data[i + 2]!)) n++;
    return n;
  };
  const near = (v: number, to: number) => Math.abs(v - to) <= 12;
  return (
    count('moment-plane', (r, g, b) => r > 150 && g < 120 && b < 110) > 200 &&
    count('timeline', (r, g, b) => near(r, 0x3b) && near(g, 0x4a) && near(b, 0x5e)) > 500
  );
}

/** One top-level task of the renderer's main thread: start (trace µs), wall and CPU ms. */
interface MainTask {
  ts: number;
  wallMs: number;
  cpuMs: number;
  from: string;
}

interface TraceEvent {
  name: string;
  ph: string;
  pid: number;
  tid: number;
  ts: number;
  dur?: number;
  tdur?: number;
  args?: { name?: string; src_file?: string; src_func?: string };
}

/** Records a trace of top-level tasks while `during` runs; returns its events. */
async function traced(page: Page, during: () => Promise<void>): Promise<TraceEvent[]> {
  const cdp = await page.context().newCDPSession(page);
  const events: TraceEvent[] = [];
  cdp.on('Tracing.dataCollected', (e) => events.push(...(e.value as unknown as TraceEvent[])));
  await cdp.send('Tracing.start', {
    transferMode: 'ReportEvents',
    traceConfig: { includedCategories: ['toplevel', 'blink.user_timing'] },
  });
  try {
    await during();
  } finally {
    const complete = new Promise((resolve) => cdp.once('Tracing.tracingComplete', resolve));
    await cdp.send('Tracing.end');
    await complete;
    await cdp.detach();
  }
  return events;
}

/** The page's main-thread tasks from the `lipsurf:drop` mark on. */
function tasksAfterDrop(events: TraceEvent[]): MainTask[] {
  const drop = events.find((e) => e.name === 'lipsurf:drop');
  if (!drop) throw new Error('the trace holds no lipsurf:drop mark');
  const main = events.find((e) => e.ph === 'M' && e.name === 'thread_name' && e.pid === drop.pid && e.args?.name === 'CrRendererMain');
  if (!main) throw new Error('the trace names no renderer main thread');
  const tasks = events
    .filter((e) => e.pid === main.pid && e.tid === main.tid && e.ph === 'X' && e.name === 'ThreadControllerImpl::RunTask')
    .filter((e) => e.ts + (e.dur ?? 0) >= drop.ts)
    .map((e) => ({
      ts: e.ts,
      wallMs: (e.dur ?? 0) / 1000,
      // A few events carry no thread time: their wall time bounds it from above.
      cpuMs: (e.tdur ?? e.dur ?? 0) / 1000,
      from: `${e.args?.src_file ?? '?'}:${e.args?.src_func ?? '?'}`,
    }));
  if (tasks.length === 0) throw new Error('the trace holds no main-thread tasks after the drop');
  return tasks;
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
  const tasks = tasksAfterDrop(events);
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
