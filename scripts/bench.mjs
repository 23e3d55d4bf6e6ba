#!/usr/bin/env node
// `npm run bench`: the speed and size figures of issue 2.
//   1. criterion benches of the core (`cargo bench -p lipsurf-core`, one core)
//   2. one 60 s, 44.1 kHz speech file (the arctic clip, resampled and repeated), analysed by
//      the native CLI and by the WASM build in headless Chromium, in the same run
//   3. the WASM module's size, raw and gzipped
//   4. the Live page on a fake microphone for 5 minutes (LIPSURF_LIVE_BENCH_S): dropped quanta
//      and sample-to-frame latency; the Train page's model build (tests/bench/live.bench.ts)
//
//   node scripts/bench.mjs --skip-criterion   only steps 2 and 3

import { execFileSync, spawnSync } from 'node:child_process';
import { mkdirSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';
import { setup, withCargoBinOnPath } from './setup.mjs';
import { wavHeader } from './wav-header.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const targetDir = process.env.CARGO_TARGET_DIR ?? join(root, 'target');
const benchDir = join(targetDir, 'bench');
const SOURCE = join(root, 'tests', 'fixtures', 'real', 'arctic_a0007.wav');
const RATE_HZ = 44_100;
const SECONDS = 60;
const NATIVE_RUNS = 7;

function sh(cmd, args, opts = {}) {
  const r = spawnSync(cmd, args, { cwd: root, stdio: 'inherit', ...opts });
  if (r.status !== 0) throw new Error(`${cmd} ${args.join(' ')} exited with ${r.status ?? r.signal}`);
}

/** Mono 16-bit PCM samples of a canonical WAV file, as floats (k / 32768). */
function readPcm16(path) {
  const b = readFileSync(path);
  if (b.toString('latin1', 0, 4) !== 'RIFF' || b.toString('latin1', 8, 12) !== 'WAVE') throw new Error(`${path}: not WAV`);
  let offset = 12;
  let fmt = null;
  while (offset + 8 <= b.length) {
    const id = b.toString('latin1', offset, offset + 4);
    const size = b.readUInt32LE(offset + 4);
    if (id === 'fmt ') {
      fmt = { channels: b.readUInt16LE(offset + 10), rate: b.readUInt32LE(offset + 12), bits: b.readUInt16LE(offset + 22) };
    }
    if (id === 'data') {
      if (!fmt || fmt.channels !== 1 || fmt.bits !== 16) throw new Error(`${path}: expected mono 16-bit PCM`);
      const n = Math.floor(Math.min(size, b.length - offset - 8) / 2);
      const out = new Float32Array(n);
      for (let i = 0; i < n; i++) out[i] = b.readInt16LE(offset + 8 + 2 * i) / 32768;
      return { samples: out, rate: fmt.rate };
    }
    offset += 8 + size + (size % 2);
  }
  throw new Error(`${path}: no data chunk`);
}

/** Band-limited resampling by a Hann-windowed sinc (cut-off at the lower Nyquist rate). */
function resample(x, fromHz, toHz) {
  const HALF_TAPS = 24;
  const ratio = toHz / fromHz;
  const cutoff = Math.min(1, ratio) * 0.95; // of the input Nyquist
  const n = Math.floor(x.length * ratio);
  const y = new Float32Array(n);
  for (let j = 0; j < n; j++) {
    const t = j / ratio;
    const centre = Math.floor(t);
    let acc = 0;
    for (let k = centre - HALF_TAPS + 1; k <= centre + HALF_TAPS; k++) {
      if (k < 0 || k >= x.length) continue;
      const d = t - k;
      const sinc = d === 0 ? 1 : Math.sin(Math.PI * cutoff * d) / (Math.PI * cutoff * d);
      const w = 0.5 + 0.5 * Math.cos((Math.PI * d) / HALF_TAPS);
      acc += x[k] * cutoff * sinc * w;
    }
    y[j] = acc;
  }
  return y;
}

function writePcm16(path, samples, rate) {
  const b = Buffer.alloc(44 + samples.length * 2);
  wavHeader(rate, samples.length * 2).copy(b);
  for (let i = 0; i < samples.length; i++) {
    b.writeInt16LE(Math.max(-32768, Math.min(32767, Math.round(samples[i] * 32767))), 44 + 2 * i);
  }
  writeFileSync(path, b);
}

/** target/bench/speech-60s-44k1.wav: the arctic clip at 44.1 kHz, repeated to 60 s. */
function makeInput() {
  mkdirSync(benchDir, { recursive: true });
  const path = join(benchDir, 'speech-60s-44k1.wav');
  const { samples, rate } = readPcm16(SOURCE);
  const once = resample(samples, rate, RATE_HZ);
  const total = RATE_HZ * SECONDS;
  const out = new Float32Array(total);
  for (let i = 0; i < total; i += once.length) out.set(once.subarray(0, Math.min(once.length, total - i)), i);
  writePcm16(path, out, RATE_HZ);
  return path;
}

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

function nativeCli(input) {
  const cli = join(targetDir, 'release', 'lipsurf');
  const times = [];
  let pulses = 0;
  for (let i = 0; i < NATIVE_RUNS + 1; i++) {
    const t0 = process.hrtime.bigint();
    const out = execFileSync(cli, ['analyze', input], { maxBuffer: 512 * 1024 * 1024, encoding: 'utf8' });
    const ms = Number(process.hrtime.bigint() - t0) / 1e6;
    if (i > 0) times.push(ms); // the first run warms the page cache
    pulses = JSON.parse(out).pulses.length;
  }
  return { ms: median(times), bestMs: Math.min(...times), pulses };
}

/** Sizes of a module of dist/assets: `lipsurf_wasm_lite` (first load) or `lipsurf_wasm` (full). */
function wasmSize(name) {
  const assets = join(root, 'dist', 'assets');
  const file = readdirSync(assets).find((f) => f.startsWith(`${name}_bg-`) && f.endsWith('.wasm'));
  if (!file) throw new Error(`dist/assets holds no ${name} module: vite build did not run`);
  const bytes = readFileSync(join(assets, file));
  return { raw: bytes.length, gzip: gzipSync(bytes, { level: 9 }).length };
}

/**
 * First-load bytes of the Animate page, gzipped as a static server would send them: the files
 * a cold load fetched (`paths`, recorded by the load bench; else every asset of dist/): JS
 * (page and worker), the WASM module (which embeds the built-in model), CSS and HTML.
 */
function firstLoadSizes(paths) {
  const gz = (path) => gzipSync(readFileSync(path), { level: 9 }).length;
  const files = (paths ?? readdirSync(join(root, 'dist', 'assets')).map((f) => `/assets/${f}`)).filter((p) =>
    p.startsWith('/assets/'),
  );
  const sum = (ext) => files.filter((f) => f.endsWith(ext)).reduce((n, f) => n + gz(join(root, 'dist', f)), 0);
  const js = sum('.js');
  const wasm = sum('.wasm');
  const css = sum('.css');
  const html = gz(join(root, 'dist', 'index.html'));
  const model = gzipSync(readFileSync(join(root, 'core', 'lib', 'assets', 'builtin-model.json')), { level: 9 }).length;
  return { js, wasm, css, html, model, total: js + wasm + css + html };
}

const kib = (n) => `${(n / 1024).toFixed(1)} KiB`;
const banner = (t) => console.log(`\n${'═'.repeat(64)}\n  ${t}\n${'═'.repeat(64)}`);

async function main() {
  withCargoBinOnPath();
  banner('setup and builds');
  await setup({ browser: true });
  sh(process.execPath, ['scripts/build-wasm.mjs']);
  sh(join(root, 'node_modules', '.bin', 'vite'), ['build', '--logLevel', 'warn']);
  sh('cargo', ['build', '--release', '-p', 'lipsurf-cli']);

  if (!process.argv.includes('--skip-criterion')) {
    banner('criterion: cargo bench -p lipsurf-core');
    sh('cargo', ['bench', '-p', 'lipsurf-core']);
  }

  banner(`${SECONDS} s of ${RATE_HZ} Hz speech: native CLI and WASM in Chromium`);
  const input = makeInput();
  console.log(`input: ${input}`);
  const native = nativeCli(input);
  console.log(`native CLI: median of ${NATIVE_RUNS} runs ${native.ms.toFixed(1)} ms (best ${native.bestMs.toFixed(1)} ms), ${native.pulses} pulses`);

  const resultFile = join(benchDir, 'wasm-bench.json');
  sh(join(root, 'node_modules', '.bin', 'playwright'), ['test', '--project', 'bench'], {
    env: { ...process.env, LIPSURF_BENCH_WAV: input, LIPSURF_BENCH_OUT: resultFile },
  });
  const wasm = JSON.parse(readFileSync(resultFile, 'utf8'));
  const size = wasmSize('lipsurf_wasm_lite');
  const fullSize = wasmSize('lipsurf_wasm');
  // The browser benches of the page (tests/bench/flow.bench.ts, app.bench.ts) write next to it.
  const readJson = (name) => {
    try {
      return JSON.parse(readFileSync(join(benchDir, name), 'utf8'));
    } catch {
      return null;
    }
  };
  const flow = readJson('flow-bench.json');
  const playback = readJson('playback-bench.json');
  const playbackLong = readJson('playback-long-bench.json');
  const load = readJson('load-bench.json');
  const live = readJson('live-bench.json');
  const train = readJson('train-bench.json');
  const memory = readJson('memory-bench.json');
  const first = firstLoadSizes(load?.assets ?? null);

  banner('figures');
  const times = (ms) => `${Math.round((SECONDS * 1000) / ms)}× real time`;
  const rows = [
    ['input', `${SECONDS} s mono ${RATE_HZ} Hz 16-bit WAV (arctic_a0007 resampled, repeated)`],
    [
      'native CLI, whole run',
      `${native.ms.toFixed(1)} ms = ${times(native.ms)}, best ${native.bestMs.toFixed(1)} ms (process start, WAV read, analysis, JSON)`,
    ],
    [
      'WASM analysis (Chromium worker)',
      `${wasm.analysisMs.toFixed(1)} ms = ${times(wasm.analysisMs)}, best ${wasm.bestAnalysisMs.toFixed(1)} ms (median of ${wasm.runs}; samples in, columns out)`,
    ],
    [
      'WASM read + analysis',
      `${wasm.roundTripMs.toFixed(1)} ms (page → worker → page, WAV read by the core included)`,
    ],
    [
      'WASM / native',
      `${(wasm.analysisMs / native.ms).toFixed(2)}× median, ${(wasm.bestAnalysisMs / native.bestMs).toFixed(2)}× best ` +
        '(WASM analysis alone vs the whole CLI run)',
    ],
    ['machine load', `${loadavg().map((l) => l.toFixed(1)).join(' ')} (1/5/15 min) on ${cpus().length} cores`],
    ['pulses', `native ${native.pulses}, WASM ${wasm.pulses}`],
    ['WASM size, first load', `${size.raw} bytes (${kib(size.raw)}) raw, ${size.gzip} bytes (${kib(size.gzip)}) gzip -9`],
    [
      'WASM size, full',
      `${fullSize.raw} bytes (${kib(fullSize.raw)}) raw, ${fullSize.gzip} bytes (${kib(fullSize.gzip)}) gzip -9 ` +
        '(Train, Live; fetched by the Animate page for model files, exports, sprite sheets)',
    ],
  ];
  const ms = (v) => `${Number(v).toFixed(1)} ms`;
  if (flow) {
    rows.push([
      'drop → animation ready',
      `${ms(flow.drop_to_animation_ready_ms)} median, best ${ms(flow.best_drop_to_animation_ready_ms)} of ${flow.runs} (target ≤ 150 ms; 60 s of 44.1 kHz speech dropped on the page)`,
    ]);
    rows.push([
      '  breakdown (medians)',
      `decode ${ms(flow.decode_ms)} (a mono WAV plays the core's samples: no browser decode), WAV read in the worker ${ms(flow.wav_read_ms)}, ` +
        `analysis ${ms(flow.analysis_ms)} (target ≤ 60 ms), timeline ${ms(flow.timeline_ms)}, transfer ${ms(flow.transfer_ms)}, ` +
        `first paint at ${ms(flow.drop_to_first_paint_ms)}`,
    ]);
    rows.push([
      "  the page's first drop",
      `ready ${ms(flow.first_drop_ready_ms)}, analysis ${ms(flow.first_drop_analysis_ms)} (after the worker's start-up warm-up; not in the medians)`,
    ]);
  }
  // The "main-thread work per frame" is the main thread's CPU time per display frame,
  // from a trace (thread time of every task from one frame's start to the next): the work
  // itself. The tick's wall time is printed beside it; on a loaded machine it also holds the
  // time the thread waited for a core, which is not work the page does.
  const workPerFrame = (p) =>
    p.cpu_per_frame_ms
      ? `main-thread CPU per display frame max ${ms(p.cpu_per_frame_ms.max)}, p99 ${ms(p.cpu_per_frame_ms.p99)}, ` +
        `median ${ms(p.cpu_per_frame_ms.median)} over ${p.cpu_per_frame_ms.frames} frames; ` +
        (p.full_gcs === undefined
          ? ''
          : `then ${p.full_gcs} full GCs in ${p.full_gc_window_s} s, Blink heap ${p.blink_heap_growth_kb_per_s} KB/s; `)
      : '';
  const wallPerFrame = (p) =>
    `wall time: tick script max ${ms(p.work_ms.max)}, p99 ${ms(p.work_ms.p99)}; tick to after rendering max ` +
    `${ms(p.frame_ms.max)}, p99 ${ms(p.frame_ms.p99)}; load ${p.load?.[0]}`;
  if (playback) {
    rows.push([
      'playback, main-thread work',
      `${workPerFrame(playback)}target ≤ 8 ms; ${playback.frames} display frames; ${wallPerFrame(playback)}`,
    ]);
    rows.push([
      'audio-to-picture offset',
      `median ${ms(playback.offset_ms.median)}, p99 |${ms(playback.offset_ms.p99)}|, max |${ms(playback.offset_ms.max)}| ` +
        `(1 frame = ${ms(playback.animation_frame_ms)}); frame shown = frame heard ${playback.frames_behind.same}×, ` +
        `one off ${playback.frames_behind.one}×, more ${playback.frames_behind.more}×`,
    ]);
  }
  if (playbackLong) {
    rows.push(['  … with a 10-minute file', `${workPerFrame(playbackLong)}${wallPerFrame(playbackLong)}`]);
  }
  rows.push([
    'first load, gzip -9',
    `${kib(first.total)} total (target ≤ 300 KB): JS ${kib(first.js)}, WASM with the built-in model ${kib(first.wasm)} ` +
      `(the model alone ${kib(first.model)}), CSS ${kib(first.css)}, HTML ${kib(first.html)}`,
  ]);
  if (load) {
    rows.push(['time to interactive', `${ms(load.tti_ms)} median, best ${ms(load.best_tti_ms)} of ${load.loads} cold loads (target ≤ 500 ms; vite preview on localhost)`]);
  }
  if (live) {
    const l = live.latency_ms;
    rows.push([
      'live run, dropped quanta',
      `${live.droppedQuanta} of ${live.quanta} in ${live.run_s} s (target 0; ${live.skippedQuanta} missed by the audio thread, ` +
        `${live.overwrittenQuanta} overwritten in the worklet ring, deepest backlog ${live.maxBacklogQuanta} of ${live.ringQuanta} quanta; ` +
        `voice worker busy ${(100 * live.workerBusyFraction).toFixed(1)} % of the time)`,
    ]);
    rows.push([
      'live latency, sample → frame',
      `median ${ms(l.median)}, p95 ${ms(l.p95)}, max ${ms(l.max)} over ${live.pulses} pulses (target ≤ 30 ms + one display ` +
        `frame of ${ms(live.display_frame_ms)}); load ${live.load.start[0]} → ${live.load.end[0]}`,
    ]);
  }
  if (train) {
    rows.push([
      'model building (Train page)',
      `first build on a fresh page: median ${ms(train.first_ms.median)}, max ${ms(train.first_ms.max)} of ${train.freshPages}; ` +
        `rebuilds median ${ms(train.rebuild_ms.median)}, max ${ms(train.rebuild_ms.max)} of ${train.rebuild_ms.count} ` +
        `(target ≤ 50 ms; ${train.takes} takes; worker warm-up at start-up ${ms(train.warmUp_ms)}); load ${train.load[0]}`,
    ]);
  }
  if (memory) {
    const mib = (v) => `${Number(v).toFixed(1)} MiB`;
    rows.push([
      '1-hour file in Chromium',
      `${memory.minutes} min mono ${memory.rate_hz} Hz (${mib(memory.file_mib)}) dropped to done in ${memory.drop_to_done_s.toFixed(1)} s; ` +
        `page JS heap ${mib(memory.js_heap_used_mib.before)} → peak ${mib(memory.js_heap_used_mib.peak)}; ` +
        `all Chromium processes' RSS ${mib(memory.chromium_rss_mib.before)} → peak ${mib(memory.chromium_rss_mib.peak)}` +
        (memory.worker_wasm_mib
          ? `; analysis worker: WASM ${mib(memory.worker_wasm_mib.after)}, ArrayBuffers peak ${mib(memory.worker_array_buffers_mib.peak)}, ` +
            `JS heap peak ${mib(memory.worker_js_heap_used_mib.peak)}`
          : ''),
    ]);
  }
  const width = Math.max(...rows.map(([k]) => k.length));
  for (const [k, v] of rows) console.log(`${k.padEnd(width)}  ${v}`);
}

main().catch((e) => {
  console.error(`bench: FAILED: ${e instanceof Error ? e.message : e}`);
  process.exit(1);
});
