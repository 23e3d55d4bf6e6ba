// Issue 8: the WASM facade never panics. A panic in WASM aborts the instance (a
// `WebAssembly.RuntimeError`, after which the module is unusable), so every fallible call must
// come back as a thrown `Error` with a message. This spec loads the facade the app ships
// (web/pkg/) in the page and feeds it every file of the fuzz corpus (tests/fixtures/corpus/)
// through every entry point — decode_wav, Analyzer.analyze, Model.from_json, ModelView,
// Animation.build with the file as settings, MouthRenderer with the file as style and its bytes
// as mouth values — then checks that a normal call still works.

import { expect, test } from '@playwright/test';
import { readdirSync, readFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { repoRoot } from './support.ts';

const PRIVATE_PATH = '/__lipsurf_facade_corpus__/';
const PKG_DIR = join(repoRoot, 'web', 'pkg');
const CORPUS_DIR = join(repoRoot, 'tests', 'fixtures', 'corpus');
const SPEECH = join(repoRoot, 'tests', 'fixtures', 'real', 'arctic_a0007.wav');

function corpusFiles(): { name: string; base64: string }[] {
  const out: { name: string; base64: string }[] = [];
  for (const dir of readdirSync(CORPUS_DIR, { withFileTypes: true })) {
    if (!dir.isDirectory()) continue;
    for (const f of readdirSync(join(CORPUS_DIR, dir.name))) {
      out.push({ name: `${dir.name}/${f}`, base64: readFileSync(join(CORPUS_DIR, dir.name, f)).toString('base64') });
    }
  }
  return out.sort((a, b) => a.name.localeCompare(b.name));
}

test.beforeEach(async ({ page }) => {
  await page.route(`**${PRIVATE_PATH}*`, (route) => {
    const name = basename(new URL(route.request().url()).pathname);
    const contentType = name.endsWith('.wasm') ? 'application/wasm' : 'text/javascript';
    return route.fulfill({ path: join(PKG_DIR, name), contentType });
  });
});

test('every corpus file through every facade entry point: a result or an Error with a message, never a trap', async ({
  page,
}) => {
  const files = corpusFiles();
  expect(files.length).toBeGreaterThan(30);
  const pageErrors: string[] = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  await page.goto('/'); // the app's origin and CSP; its UI is not used

  const report = await page.evaluate(
    async ({ base, files, speech }) => {
      const wasm = await import(`${base}lipsurf_wasm.js`);
      await wasm.default({ module_or_path: `${base}lipsurf_wasm_bg.wasm` });
      const bytesOf = (b64: string) => Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const problems: string[] = [];
      const counts: Record<string, { ok: number; refused: number }> = {};
      /** Runs `f`; a throw must be an Error (not a trap) with a message. */
      function attempt<T>(file: string, what: string, f: () => T): T | undefined {
        const c = (counts[what] ??= { ok: 0, refused: 0 });
        try {
          const v = f();
          c.ok++;
          return v;
        } catch (e) {
          c.refused++;
          if (e instanceof WebAssembly.RuntimeError) problems.push(`${file} ${what}: trap ${e.message}`);
          else if (!(e instanceof Error)) problems.push(`${file} ${what}: threw a non-Error ${String(e)}`);
          else if (!e.message.trim()) problems.push(`${file} ${what}: an Error without a message`);
          return undefined;
        }
      }
      const finite = (file: string, what: string, values: ArrayLike<number>) => {
        for (let i = 0; i < values.length; i++) {
          if (!Number.isFinite(values[i])) {
            problems.push(`${file} ${what}: value ${i} is ${values[i]}`);
            return;
          }
        }
      };

      const model = wasm.Model.builtin();
      const speechWav = wasm.decode_wav(bytesOf(speech));
      const speechSamples = speechWav.samples();
      const speechRate = speechWav.sample_rate_hz;
      speechWav.free();
      const analyzer = new wasm.Analyzer();
      const good = analyzer.analyze(speechSamples.subarray(0, 16_000), speechRate);
      const goodPrediction = wasm.Prediction.predict(good, model);

      for (const { name, base64 } of files) {
        const bytes = bytesOf(base64);
        const text = new TextDecoder().decode(bytes);
        // WAV reading, then the analysis of what was read.
        const decoded = attempt(name, 'decode_wav', () => wasm.decode_wav(bytes));
        if (decoded) {
          const samples = decoded.samples();
          finite(name, 'decoded samples', samples);
          const result = attempt(name, 'analyze(decoded)', () => analyzer.analyze(samples, decoded.sample_rate_hz));
          // The worker's call: the same samples analysed where they are, in WASM memory.
          const inPlace = attempt(name, 'analyze_decoded_with_progress', () =>
            analyzer.analyze_decoded_with_progress(decoded, () => undefined),
          );
          if (!result !== !inPlace) problems.push(`${name}: only one of the copied and the in-place analyses failed`);
          if (result && inPlace) {
            const same = (a: ArrayLike<number>, b: ArrayLike<number>) =>
              a.length === b.length && Array.from(a).every((v, i) => Object.is(v, b[i]));
            const columns = (r: typeof result) =>
              [r.pulses_t_s(), r.pulses_mean_khz(), r.pulses_variance_khz2(), r.segments_end_s(), r.segments_kind()];
            const [a, b] = [columns(result), columns(inPlace)];
            if (!a.every((col, i) => same(col, b[i]!))) {
              problems.push(`${name}: the in-place analysis differs from the copied samples'`);
            }
          }
          inPlace?.free();
          if (result) {
            finite(name, 'pulse means', result.pulses_mean_khz());
            const p = wasm.Prediction.predict(result, model);
            finite(name, 'predicted jaw', p.jaw());
            const anim = attempt(name, 'Animation.build(decoded)', () => wasm.Animation.build(result, p, null));
            if (anim) finite(name, 'frames', anim.frames_jaw());
            anim?.free();
            p.free();
            result.free();
          }
          decoded.free();
        }
        // The raw bytes as 16-bit samples at a rate the file's first bytes choose.
        const i16 = new Int16Array(bytes.buffer, 0, bytes.length >> 1);
        const samples = Float32Array.from(i16, (v) => v / 32768);
        const rate = [8000, 16000, 44100, 192000, 0, 7999, 4_000_000_000][(bytes[0] ?? 0) % 7]!;
        attempt(name, 'analyze(raw)', () => analyzer.analyze(samples, rate))?.free();
        // Arbitrary float bit patterns, NaN and inf included.
        const f32 = new Float32Array(bytes.buffer, 0, bytes.length >> 2);
        attempt(name, 'analyze(f32)', () => analyzer.analyze(f32, 16000))?.free();
        attempt(name, 'new Analyzer(text)', () => new wasm.Analyzer(text))?.free();
        // The text as a model, in both handles.
        attempt(name, 'Model.from_json', () => wasm.Model.from_json(text))?.free();
        const view = attempt(name, 'new ModelView(text)', () => new wasm.ModelView(text));
        if (view) {
          finite(name, 'model grid', view.grid(8, 8));
          view.free();
        }
        // The text as timeline settings and as a mouth style; the bytes as mouth values.
        attempt(name, 'Animation.build(settings)', () => wasm.Animation.build(good, goodPrediction, text))?.free();
        attempt(name, 'new MouthRenderer(style)', () => new wasm.MouthRenderer(64, text))?.free();
        const size = [16, 64, 15, 0, 5000][(bytes[1] ?? 0) % 5]!;
        const renderer = attempt(name, 'new MouthRenderer(size)', () => new wasm.MouthRenderer(size));
        if (renderer) {
          for (let i = 0; i + 4 <= f32.length && i < 64; i += 4) {
            attempt(name, 'render', () => renderer.render(f32[i]!, f32[i + 1]!, f32[i + 2]!, f32[i + 3]!));
          }
          attempt(name, 'render_into(wrong size)', () => renderer.render_into(1, 0, 0, 0, bytes));
          renderer.free();
        }
      }

      // The module still works: a whole normal pass.
      const result = analyzer.analyze(speechSamples, speechRate);
      const prediction = wasm.Prediction.predict(result, model);
      const anim = wasm.Animation.build(result, prediction, null);
      const mouth = new wasm.MouthRenderer(64);
      const pixels = mouth.render(1, 0.15, 0, 0);
      const after = { pulses: result.pulse_count, frames: anim.frame_count, pixels: pixels.length };
      return { problems, counts, after };
    },
    { base: PRIVATE_PATH, files, speech: readFileSync(SPEECH).toString('base64') },
  );
  console.log(`facade corpus: ${files.length} files; calls per entry point (ok / refused):`);
  for (const [what, c] of Object.entries(report.counts)) console.log(`  ${what}: ${c.ok} / ${c.refused}`);
  expect(report.problems).toEqual([]);
  expect(pageErrors).toEqual([]);
  expect(report.after.pulses).toBeGreaterThan(200);
  expect(report.after.frames).toBeGreaterThan(100);
  expect(report.after.pixels).toBe(64 * 64 * 4);
  // Both outcomes occur: the corpus holds good and bad files for each reader.
  expect(report.counts['decode_wav']!.ok).toBeGreaterThan(5);
  expect(report.counts['decode_wav']!.refused).toBeGreaterThan(5);
  expect(report.counts['Model.from_json']!.ok).toBeGreaterThan(0);
  expect(report.counts['Model.from_json']!.refused).toBeGreaterThan(5);
});
