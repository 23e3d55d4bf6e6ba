// Browser benches of the Train and Live pages (driven by scripts/bench.mjs, which prints them):
//   - live: the Live page on Chromium's fake microphone playing real speech (the arctic clip,
//     looped by the fake device) for LIPSURF_LIVE_BENCH_S seconds (300 by default): dropped
//     quanta by cause, the worklet ring's deepest backlog, and the latency from a sample
//     entering the worklet to the display frame drawing the mouth that reflects it (stamped on
//     the AudioContext clock; median, 95th percentile and maximum over every pulse of the run);
//   - train: the model build on freshly loaded Train pages (new profiles, so nothing compiled
//     is cached) from eight restored takes (the espeak fixtures): each page's first build, and
//     nine more on each.
// Figures go next to LIPSURF_BENCH_OUT as live-bench.json and train-bench.json. Too long for
// `npm test`; tests/e2e/live.spec.ts runs a 12 s version of the live run.

import { readFileSync, writeFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { dirname, join } from 'node:path';
import { expect, test } from '@playwright/test';
import { fixture } from '../e2e/support.ts';
import { launchWithMic, openPage, profileDir, SOUNDS, soundFixture } from '../e2e/voice-support.ts';

const LIVE_S = Number(process.env['LIPSURF_LIVE_BENCH_S'] || 300);
/** How often the run's progress is printed. */
const REPORT_EVERY_S = 30;
const REBUILDS = 9;
/**
 * Seconds between the page being ready and the first build: 0 is the worst case (the build
 * follows the page load at once); a speaker takes a minute or more to record the takes.
 */
const BUILD_AFTER_S = Number(process.env['LIPSURF_TRAIN_BENCH_WAIT_S'] || 0);
/** Fresh browsers, each building once cold and REBUILDS times more. */
const FRESH_PAGES = 5;

const load = () => loadavg().map((l) => Number(l.toFixed(2)));

function output(name: string): string | null {
  const out = process.env['LIPSURF_BENCH_OUT'];
  return out ? join(dirname(out), name) : null;
}

/** Mono 16-bit PCM samples of a canonical WAV file, as floats, and the rate. */
function readPcm16(path: string): { samples: number[]; rateHz: number } {
  const b = readFileSync(path);
  let offset = 12;
  let rateHz = 0;
  while (offset + 8 <= b.length) {
    const id = b.toString('latin1', offset, offset + 4);
    const size = b.readUInt32LE(offset + 4);
    if (id === 'fmt ') {
      if (b.readUInt16LE(offset + 10) !== 1 || b.readUInt16LE(offset + 22) !== 16) throw new Error(`${path}: not mono 16-bit`);
      rateHz = b.readUInt32LE(offset + 12);
    } else if (id === 'data') {
      const samples: number[] = [];
      for (let i = 0; i + 1 < size && offset + 8 + i + 1 < b.length; i += 2) samples.push(b.readInt16LE(offset + 8 + i) / 32768);
      return { samples, rateHz };
    }
    offset += 8 + size + (size % 2);
  }
  throw new Error(`${path}: no data chunk`);
}

test('live: a long run on the fake microphone — dropped quanta and latency', async ({ baseURL }) => {
  const out = output('live-bench.json');
  test.skip(!out, 'run through `npm run bench`');
  test.setTimeout(90_000 + LIVE_S * 1000);
  const profile = profileDir();
  const context = await launchWithMic(profile.dir, baseURL!, fixture('real/arctic_a0007.wav'));
  try {
    const page = await openPage(context, '/live.html');
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(page.locator('#app')).toHaveAttribute('data-mic', 'on');
    const loadAtStart = load();
    for (let t = 0; t < LIVE_S; t += REPORT_EVERY_S) {
      await page.waitForTimeout(Math.min(REPORT_EVERY_S, LIVE_S - t) * 1000);
      const s = await page.evaluate(() => ({ d: window.__lipsurfLive!.dropped(), l: window.__lipsurfLive!.latencySummary() }));
      console.log(
        `live bench ${Math.min(LIVE_S, t + REPORT_EVERY_S)} s: ${s.d.dropped} of ${s.d.quanta} quanta dropped, ` +
          `latency median ${s.l.median_ms.toFixed(1)} ms over ${s.l.count} pulses (load ${load()[0]})`,
      );
    }
    const r = await page.evaluate(() => ({
      dropped: window.__lipsurfLive!.dropped(),
      latency: window.__lipsurfLive!.latencySummary(),
      frames: window.__lipsurfLive!.frameIntervals_ms(),
    }));
    await expect(page.locator('#app')).toHaveAttribute('data-mic', 'on');
    const sortedFrames = [...r.frames].sort((a, b) => a - b);
    const result = {
      run_s: LIVE_S,
      quanta: r.dropped.quanta,
      droppedQuanta: r.dropped.dropped,
      skippedQuanta: r.dropped.skipped,
      overwrittenQuanta: r.dropped.overwritten,
      maxBacklogQuanta: r.dropped.maxBacklog,
      ringQuanta: r.dropped.ringQuanta,
      /** The voice worker's wall time on the blocks per second of audio (a share of one core, on a loaded machine). */
      workerBusyFraction: r.dropped.workerBusy_ms / ((r.dropped.quanta * 128 * 1000) / r.dropped.sampleRateHz),
      pulses: r.latency.count,
      latency_ms: { median: r.latency.median_ms, p95: r.latency.p95_ms, max: r.latency.max_ms },
      display_frame_ms: sortedFrames[Math.floor(sortedFrames.length / 2)] ?? NaN,
      load: { start: loadAtStart, end: load() },
      cores: cpus().length,
    };
    console.log(JSON.stringify(result));
    expect(result.quanta).toBeGreaterThan(0);
    expect(result.pulses).toBeGreaterThan(0);
    writeFileSync(out!, JSON.stringify(result, null, 2) + '\n');
  } finally {
    await context.close();
    profile.remove();
  }
});

/** One fresh browser (new profile: no compiled-code cache): the first build, then `REBUILDS` more. */
async function buildOnFreshPage(baseURL: string, takes: object[]): Promise<{ first_ms: number; warmUp_ms: number; rebuilds_ms: number[] }> {
  const profile = profileDir();
  const context = await launchWithMic(profile.dir, baseURL, null);
  try {
    const page = await openPage(context, '/train.html');
    await page.evaluate(
      (takes) =>
        new Promise<void>((resolve, reject) => {
          const open = indexedDB.open('lipsurf-train-session', 1);
          open.onupgradeneeded = () => open.result.createObjectStore('takes', { keyPath: 'id' });
          open.onerror = () => reject(open.error);
          open.onsuccess = () => {
            const tx = open.result.transaction('takes', 'readwrite');
            for (const t of takes as { samples: number[] }[]) tx.objectStore('takes').put({ ...t, samples: Float32Array.from(t.samples) });
            tx.oncomplete = () => {
              open.result.close();
              resolve();
            };
            tx.onerror = () => reject(tx.error);
          };
        }),
      takes,
    );
    await page.reload();
    const app = page.locator('#app');
    await expect(app).toHaveAttribute('data-state', 'idle', { timeout: 30_000 });
    await expect(app).toHaveAttribute('data-takes', String(takes.length));
    await page.waitForTimeout(BUILD_AFTER_S * 1000);
    await page.getByRole('button', { name: 'Build model' }).click();
    await expect(app).toHaveAttribute('data-build', 'done', { timeout: 30_000 });
    return {
      first_ms: Number(await app.getAttribute('data-build-ms')),
      warmUp_ms: Number(await app.getAttribute('data-warm-up-ms')),
      rebuilds_ms: await page.evaluate((n) => window.__lipsurfTrain!.rebuildMs(n), REBUILDS),
    };
  } finally {
    await context.close();
    profile.remove();
  }
}

const median = (v: number[]) => [...v].sort((a, b) => a - b)[Math.floor(v.length / 2)]!;

test('train: the first model build on fresh pages and the rebuilds', async ({ baseURL }) => {
  const out = output('train-bench.json');
  test.skip(!out, 'run through `npm run bench`');
  test.setTimeout(60_000 + FRESH_PAGES * 30_000);
  // The eight fixtures, each repeated to 3 s (a take's length), as the session's takes.
  const takes = SOUNDS.map(([sound], k) => {
    const { samples, rateHz } = readPcm16(soundFixture(sound));
    const long: number[] = [];
    while (long.length < 3 * rateHz) long.push(...samples);
    return { id: `bench-${k}`, sound, source: `${sound} take 1`, sampleRateHz: rateHz, samples: long, savedAt_ms: k };
  });
  const runs = [];
  for (let i = 0; i < FRESH_PAGES; i++) runs.push(await buildOnFreshPage(baseURL!, takes));
  const firsts = runs.map((r) => r.first_ms);
  const rebuilds = runs.flatMap((r) => r.rebuilds_ms);
  const result = {
    takes: takes.length,
    buildAfter_s: BUILD_AFTER_S,
    freshPages: FRESH_PAGES,
    first_ms: { median: median(firsts), max: Math.max(...firsts), all: firsts },
    rebuild_ms: { median: median(rebuilds), max: Math.max(...rebuilds), count: rebuilds.length },
    warmUp_ms: median(runs.map((r) => r.warmUp_ms)),
    load: load(),
    cores: cpus().length,
  };
  console.log(JSON.stringify(result));
  for (const r of runs) {
    expect(r.first_ms).toBeGreaterThan(0);
    expect(Number.isFinite(r.warmUp_ms), 'the voice worker warm-up failed (see the browser console)').toBe(true);
  }
  writeFileSync(out!, JSON.stringify(result, null, 2) + '\n');
});
