// A long WAV file made from the arctic fixture, a check that the views have drawn it, and the
// main thread's tasks from a Chromium trace (their thread CPU time): for the long-file spec and
// the playback bench.

import { readFileSync } from 'node:fs';
import type { Page } from '@playwright/test';
import { ARCTIC, wavHeader } from './support.ts';

/**
 * The arctic clip (4 s, 16 kHz) played back to back at speeds from 0.97 to 1.03 (linear
 * interpolation), so every repeat has its own pulses and moments, to `minutes` as a stereo
 * 16-bit WAV (right is the left at half level).
 */
export function longStereoWav(minutes: number): Buffer {
  const clip = readFileSync(ARCTIC).subarray(44);
  const clipFrames = clip.length / 2;
  const frames = 16_000 * 60 * minutes;
  const out = Buffer.alloc(44 + frames * 4);
  wavHeader(16_000, frames * 4, 2).copy(out);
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
export function viewsDrawn(): boolean {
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
export interface MainTask {
  ts: number;
  wallMs: number;
  cpuMs: number;
  from: string;
}

export interface TraceEvent {
  name: string;
  ph: string;
  pid: number;
  tid: number;
  ts: number;
  dur?: number;
  tdur?: number;
  args?: { name?: string; src_file?: string; src_func?: string };
}

/** Records a trace of top-level tasks (and of `extraCategories`) while `during` runs; returns its events. */
export async function traced(page: Page, during: () => Promise<void>, extraCategories: string[] = []): Promise<TraceEvent[]> {
  const cdp = await page.context().newCDPSession(page);
  const events: TraceEvent[] = [];
  cdp.on('Tracing.dataCollected', (e) => events.push(...(e.value as unknown as TraceEvent[])));
  await cdp.send('Tracing.start', {
    transferMode: 'ReportEvents',
    traceConfig: { includedCategories: ['toplevel', 'blink.user_timing', ...extraCategories] },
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

/** The thread-name event of a renderer's main thread in a trace (of process `pid`, or the first named). */
export function rendererMainThread(events: TraceEvent[], pid?: number): TraceEvent | undefined {
  return events.find(
    (e) => e.ph === 'M' && e.name === 'thread_name' && e.args?.name === 'CrRendererMain' && (pid === undefined || e.pid === pid),
  );
}

/**
 * The page's main-thread tasks in a trace, from the user-timing mark `fromMark` on (or all
 * of them); the main thread is the renderer's that holds the mark, or the first one named.
 */
export function mainThreadTasks(events: TraceEvent[], fromMark?: string): MainTask[] {
  const drop = fromMark ? events.find((e) => e.name === fromMark) : rendererMainThread(events);
  if (!drop) throw new Error(`the trace holds no ${fromMark ?? 'renderer main thread'}`);
  const main = rendererMainThread(events, drop.pid);
  if (!main) throw new Error('the trace names no renderer main thread');
  const tasks = events
    .filter((e) => e.pid === main.pid && e.tid === main.tid && e.ph === 'X' && e.name === 'ThreadControllerImpl::RunTask')
    .filter((e) => !fromMark || e.ts + (e.dur ?? 0) >= drop.ts)
    .map((e) => ({
      ts: e.ts,
      wallMs: (e.dur ?? 0) / 1000,
      // A few events carry no thread time: their wall time bounds it from above.
      cpuMs: (e.tdur ?? e.dur ?? 0) / 1000,
      from: `${e.args?.src_file ?? '?'}:${e.args?.src_func ?? '?'}`,
    }));
  if (tasks.length === 0) throw new Error('the trace holds no main-thread tasks');
  return tasks;
}
