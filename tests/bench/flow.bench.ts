// Browser bench of the flow: 60 s of 44.1 kHz speech dropped on the page, timed from the
// drop event to the animation being ready (decode, analysis, model, timeline and the first
// mouth picture), with where the time went, and the analysis alone. Each drop lands on an
// idle page; the page's first drop, whose module code is still being compiled in tiers, is
// reported apart. Prints the figures and writes them next to LIPSURF_BENCH_OUT as
// flow-bench.json.

import { writeFileSync, readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { expect, test } from '@playwright/test';

const RUNS = 7;

test('drop-to-animation-ready for 60 s of speech', async ({ page }) => {
  const input = process.env['LIPSURF_BENCH_WAV'];
  const output = process.env['LIPSURF_BENCH_OUT'];
  test.skip(!input || !output, 'run through `npm run bench` (sets LIPSURF_BENCH_WAV and LIPSURF_BENCH_OUT)');
  const wav = readFileSync(input!);
  await page.route('**/__bench/flow.wav', (route) => route.fulfill({ status: 200, contentType: 'audio/wav', body: wav }));
  await page.goto('/');
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 15_000 });

  const figures = await page.evaluate(async (runs) => {
    const bytes = await (await fetch('/__bench/flow.wav')).arrayBuffer();
    const rows: Record<string, number>[] = [];
    let first = { ready: NaN, analysis: NaN };
    /** Resolves when the main thread has had three whole idle periods (~50 ms each) in a row. */
    const quiet = () =>
      new Promise<void>((resolve) => {
        let calm = 0;
        const started = performance.now();
        const check = (deadline: IdleDeadline) => {
          calm = deadline.timeRemaining() >= 45 ? calm + 1 : 0;
          if (calm >= 3 || performance.now() - started > 5000) resolve();
          else requestIdleCallback(check);
        };
        requestIdleCallback(check);
      });
    const waitFor = (name: string) =>
      new Promise<void>((resolve) => {
        const poll = () => (performance.getEntriesByName(name).length ? resolve() : setTimeout(poll, 1));
        poll();
      });
    for (let i = 0; i < runs + 1; i++) {
      performance.clearMarks();
      const dt = new DataTransfer();
      // A new File each run (as a user's new drop): nothing is cached across files.
      dt.items.add(new File([bytes], `speech-${i}.wav`, { type: 'audio/wav' }));
      const ready = waitFor('lipsurf:animation-ready');
      document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
      await ready;
      await waitFor('lipsurf:first-paint');
      const m = performance.measure('ready', 'lipsurf:drop', 'lipsurf:animation-ready');
      const p = performance.measure('paint', 'lipsurf:drop', 'lipsurf:first-paint');
      // Each drop lands on an idle page, as a user's does: the views of the model that
      // follow (the worker's model view, the heat maps, the track raster) have finished, so
      // their work does not share the two cores with the next analysis.
      await quiet();
      if (i === 0) {
        first = { ready: m.duration, analysis: window.__lipsurf!.last!.analysisMs };
        continue; // warm-up: the module's code is compiled in tiers as it first runs
      }
      const last = window.__lipsurf!.last!;
      rows.push({
        ready: m.duration,
        paint: p.duration,
        decode: last.decodeMs,
        read: last.readMs,
        analysis: last.analysisMs,
        timeline: last.timelineMs,
        transfer: last.transferMs,
      });
    }
    return { rows, first, durationS: window.__lipsurf!.last!.analysis.duration_s };
  }, RUNS);
  const median = (v: number[]) => {
    const s = [...v].sort((a, b) => a - b);
    return s.length % 2 ? s[(s.length - 1) / 2]! : (s[s.length / 2 - 1]! + s[s.length / 2]!) / 2;
  };
  const col = (k: string) => median(figures.rows.map((r) => r[k]!));
  const result = {
    input_s: figures.durationS,
    runs: figures.rows.length,
    drop_to_animation_ready_ms: col('ready'),
    best_drop_to_animation_ready_ms: Math.min(...figures.rows.map((r) => r['ready']!)),
    drop_to_first_paint_ms: col('paint'),
    decode_ms: col('decode'),
    wav_read_ms: col('read'),
    analysis_ms: col('analysis'),
    timeline_ms: col('timeline'),
    transfer_ms: col('transfer'),
    all_ready_ms: figures.rows.map((r) => r['ready']!),
    first_drop_ready_ms: figures.first.ready,
    first_drop_analysis_ms: figures.first.analysis,
  };
  console.log(
    `flow bench: ${result.input_s.toFixed(1)} s of speech: drop-to-animation-ready ${result.drop_to_animation_ready_ms.toFixed(1)} ms ` +
      `(best ${result.best_drop_to_animation_ready_ms.toFixed(1)}, target ≤ 150 ms), analysis ${result.analysis_ms.toFixed(1)} ms ` +
      `(target ≤ 60 ms), median of ${result.runs}; decode ${result.decode_ms.toFixed(1)} ms (beside the worker), ` +
      `WAV read ${result.wav_read_ms.toFixed(1)}, timeline ${result.timeline_ms.toFixed(1)}, transfer ${result.transfer_ms.toFixed(1)}, ` +
      `first paint at ${result.drop_to_first_paint_ms.toFixed(1)} ms; the page's first drop (not counted): ready ` +
      `${result.first_drop_ready_ms.toFixed(1)} ms, analysis ${result.first_drop_analysis_ms.toFixed(1)} ms`,
  );
  writeFileSync(join(dirname(output!), 'flow-bench.json'), JSON.stringify(result, null, 2) + '\n');
});
