// The lipsurf worker: the page's only worker and its only WASM instance besides the mouth
// renderer's. It loads the facade once at start-up (the page spawns it at load, not at the
// drop), reads WAV files itself (a Blob travels without a copy, the bytes are read here, off
// the page's thread), analyses once per file and analysis settings, then predicts, builds
// timelines and exports from what it keeps, so a change of model or settings re-runs only the
// stages it touches. A failed load leaves the previous file's state untouched.
//
// A long WAV file (protocol.ts: STREAM_MIN_S) is kept as its Blob, never as its bytes or
// samples: every pass over it (the analysis' two, another analysis for other settings, the
// waveform) reads it again in slices through the core's WAV decoder (WavStream). Requests are
// handled one at a time, in order: a pass awaits its slices, and a request coming meanwhile
// (a move to the full module above all) must not run between them.
//
// Two builds of the facade: the first-load module (lipsurf_wasm_lite: WAV reading, analysis,
// the built-in model, timelines, model views), which the page compiles at start-up, and the
// full one (model files, exports, sprite sheets, files over 2 minutes in slices or 20 in
// blocks), fetched the first time a request needs it.
// The worker then moves to the full module: it frees the first one's handles and rebuilds the
// loaded file's stages from the samples or the Blob it keeps, so every handle comes from one instance.

import type * as Full from '../pkg/lipsurf_wasm.js';
import type { AnalysisResult, Analyzer, Animation, DecodedWav, Model, ModelView, Prediction } from '../pkg/lipsurf_wasm.js';
import type * as Lite from '../pkg/lipsurf_wasm_lite.js';
import {
  assertNever,
  transferablesOf,
  waveformPeaks,
  type AnalysisColumns,
  type AudioPayload,
  type FromWorker,
  type InitMessage,
  type ModelJson,
  type ModelViewRequest,
  type PcmAudio,
  type SampleSource,
  type TimelineColumns,
  type TimelineSettingsPatch,
  type ToWorker,
  type WaveformPeaks,
  mayReadInSlices,
  readsInSlices,
} from '../shared/protocol.ts';
import { readWavHeader } from '../shared/audio.ts';
import { syntheticVowel } from '../shared/synthetic.ts';
import { monoWav } from '../shared/wav.ts';
import { modelViewColumns } from './model-view-columns.ts';

declare const self: DedicatedWorkerGlobalScope;

/** Progress messages are sent at most this often. */
const PROGRESS_INTERVAL_MS = 50;

function post(message: FromWorker): void {
  self.postMessage(message, transferablesOf(message));
}

/** A trap (a Rust panic aborts) leaves the instance unusable; everything else is a JsError. */
function isTrap(e: unknown): boolean {
  return e instanceof WebAssembly.RuntimeError;
}

function messageOf(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

/** The core's WAV reader refused the bytes and the request brought no decoded samples. */
class NeedsPcm extends Error {}

/**
 * The facade in use. The first-load module offers a subset of the full one's exports (the
 * same classes and functions, built from the same sources); the members it lacks are only
 * called after `useFull()`, which swaps this for the full module. Set once the first-load
 * module is instantiated (`ready`); requests only run after that.
 */
let api = undefined as unknown as typeof Full;
let fullLoaded = false;
let fullLoading: Promise<void> | null = null;

/** The linear memories of the modules instantiated here (the first-load one, then the full one). */
const wasmMemories: WebAssembly.Memory[] = [];
// Read by the memory bench through Playwright's handle on this worker: the bytes of WASM memory
// the worker holds (a memory only grows, so this is also its peak).
(self as unknown as { __lipsurfWasmBytes: () => number }).__lipsurfWasmBytes = () =>
  wasmMemories.reduce((sum, m) => sum + m.buffer.byteLength, 0);

/** Set by the page's `init` message: the module it compiled, or null to fetch it here. */
let startInit: (module: WebAssembly.Module | null) => void = () => undefined;
const ready = new Promise<WebAssembly.Module | null>((resolve) => {
  startInit = resolve;
})
  .then(async (module) => {
    // The glue by URL, the same asset the page imports (see importLiteGlue in web/ui/lipsurf.ts).
    const url = new URL('../pkg/lipsurf_wasm_lite.js', import.meta.url);
    const lite = (await import(/* @vite-ignore */ url.href)) as typeof Lite;
    const instance = await lite.default({
      module_or_path: module ?? new URL('../pkg/lipsurf_wasm_lite_bg.wasm', import.meta.url),
    });
    wasmMemories.push(instance.memory);
    api = lite as unknown as typeof Full;
  });
ready.then(
  () => {
    post({ type: 'ready' });
    queue = queue.then(warmUp);
  },
  (e: unknown) =>
    post({
      type: 'error',
      id: null,
      message: `the analysis module did not load: ${messageOf(e)}`,
      fatal: true,
      needsPcm: false,
    }),
);

/** A model handle and the key it was made from. */
interface LoadedModel {
  key: ModelJson;
  model: Model;
  analysisSettings: string;
}

/** A long WAV file, kept as its Blob and read in slices on every pass (see STREAM_MIN_S). */
interface WavBlob {
  blob: Blob;
  /** The file's first bytes, which hold its header: each pass makes its decoder from them. */
  head: Uint8Array<ArrayBuffer>;
  sampleRateHz: number;
  frames: number;
}

/**
 * A file's audio: its samples in JS, the core's reading of a WAV file held in WASM memory
 * (analysed there: its samples are copied out only for the page and the waveform, and into JS
 * for good on a move to the full module, whose memory is another), or for a long WAV file the
 * Blob its samples are read from.
 */
type Audio = { kind: 'pcm'; pcm: PcmAudio } | { kind: 'decoded'; decoded: DecodedWav } | { kind: 'blob'; wav: WavBlob };

/** The samples of `audio` (not a long file's) in JS: the worker's own, or a copy out of WASM memory. */
function pcmOf(audio: Exclude<Audio, { kind: 'blob' }>): PcmAudio {
  if (audio.kind === 'pcm') return audio.pcm;
  return { samples: audio.decoded.samples(), sampleRateHz: audio.decoded.sample_rate_hz };
}

/** Frees the WASM side of `audio` (a decoded WAV file's samples). */
function freeAudio(audio: Audio): void {
  if (audio.kind === 'decoded') audio.decoded.free();
}

/** The loaded file: its audio, its analyses (one per analysis settings), and the stages after them. */
interface FileState {
  audio: Audio;
  source: SampleSource;
  wavReaderError: string | null;
  /** Analyses by analysis settings; `current` is the one the prediction and animation come from. */
  analyses: Map<string, AnalysisResult>;
  current: string;
  prediction: { model: Model; settings: string; value: Prediction } | null;
  animation: Animation | null;
  /** The model and timeline settings of the last animation (to rebuild it on the full module). */
  modelKey: ModelJson;
  settings: TimelineSettingsPatch;
}

let model: LoadedModel | null = null;
let file: FileState | null = null;
/** Analyzers by settings JSON ('' = the core's defaults): each owns its FFT plans. */
const analyzers = new Map<string, Analyzer>();
/** The last model read for the views, kept while requests name the same document. */
let modelView: { json: ModelJson; view: ModelView } | null = null;

/**
 * Loads the full module (once) and moves to it: the first module's handles are freed and the
 * loaded file keeps only its audio and settings, so its stages are rebuilt on the full one.
 */
function useFull(): Promise<void> {
  if (fullLoaded) return Promise.resolve();
  fullLoading ??= (async () => {
    const full = await import('../pkg/lipsurf_wasm.js');
    const instance = await full.default({ module_or_path: new URL('../pkg/lipsurf_wasm_bg.wasm', import.meta.url) });
    wasmMemories.push(instance.memory);
    model?.model.free();
    model = null;
    modelView?.view.free();
    modelView = null;
    for (const a of analyzers.values()) a.free();
    analyzers.clear();
    if (file) {
      if (file.audio.kind === 'decoded') {
        const audio = file.audio;
        file.audio = { kind: 'pcm', pcm: pcmOf(audio) };
        freeAudio(audio);
      }
      freeStages(file);
      file.analyses.clear();
      file.prediction = null;
      file.animation = null;
    }
    api = full;
    fullLoaded = true;
  })();
  fullLoading.catch(() => {
    fullLoading = null; // a failed fetch may be retried by the next request
  });
  return fullLoading;
}

/** Whether `message` needs the full module: a model document, an export or a sprite sheet. */
function needsFull(message: ToWorker): boolean {
  switch (message.type) {
    case 'load':
    case 'animate':
      return message.model !== null;
    case 'model-view':
      return message.modelJson !== null;
    case 'export':
    case 'sprite-sheet':
      return true;
    case 'analyze':
    case 'peaks':
      return false;
    default:
      return assertNever(message);
  }
}

function modelFor(key: ModelJson): LoadedModel {
  if (model && model.key === key) return model;
  const m = key === null ? api.Model.builtin() : api.Model.from_json(key);
  const next = { key, model: m, analysisSettings: m.analysis_settings_json() };
  model?.model.free();
  model = next;
  return next;
}

function analyzerFor(settingsJson: string): Analyzer {
  let a = analyzers.get(settingsJson);
  if (!a) {
    a = settingsJson === '' ? new api.Analyzer() : new api.Analyzer(settingsJson);
    analyzers.set(settingsJson, a);
  }
  return a;
}

function columns(result: AnalysisResult): AnalysisColumns {
  return {
    sample_rate_hz: result.sample_rate_hz,
    duration_s: result.duration_s,
    pulses: {
      t_s: result.pulses_t_s(),
      period_s: result.pulses_period_s(),
      f0_hz: result.pulses_f0_hz(),
      mean_khz: result.pulses_mean_khz(),
      variance_khz2: result.pulses_variance_khz2(),
    },
    segments: { start_s: result.segments_start_s(), end_s: result.segments_end_s(), kind: result.segments_kind() },
  };
}

function timelineColumns(a: Animation): TimelineColumns {
  return {
    fps: a.fps,
    duration_s: a.duration_s,
    end_s: a.end_s,
    t_s: a.frames_t_s(),
    jaw: a.frames_jaw(),
    flare: a.frames_flare(),
    edges: a.frames_edges(),
    corners: a.frames_corners(),
    closure: a.frames_closure(),
    closures: { start_s: a.closures_start_s(), end_s: a.closures_end_s(), detected: a.closures_source() },
    utterances: { start_s: a.utterances_start_s(), end_s: a.utterances_end_s() },
  };
}

interface Input {
  audio: Audio;
  source: SampleSource;
  wavReaderError: string | null;
  readMs: number;
}

/** Bytes read for a WAV file's header (the chunks writers put before the data fit in it). */
const HEAD_BYTES = 64 * 1024;

/**
 * A long WAV file the core's decoder reads as it is, as a `WavBlob` (its header read); null
 * for a short file and for one the decoder refuses (the whole read then gives its message).
 */
async function wavBlobOf(blob: Blob): Promise<WavBlob | null> {
  // Files too small to be long are not even opened (this is the short clips' path).
  if (!readsInSlices(blob.size, Infinity, 1)) return null;
  const head = new Uint8Array(await blob.slice(0, HEAD_BYTES).arrayBuffer());
  // The core's sliced reader is in the full module: only a file that may be long moves to it.
  if (!mayReadInSlices(blob.size, readWavHeader(head.buffer))) return null;
  await useFull();
  let stream;
  try {
    stream = new api.WavStream(head, blob.size);
  } catch (e) {
    if (isTrap(e)) throw e;
    return null;
  }
  try {
    const wav = { blob, head, sampleRateHz: stream.sample_rate_hz, frames: stream.frame_count };
    return readsInSlices(blob.size, wav.frames, wav.sampleRateHz) ? wav : null;
  } finally {
    stream.free();
  }
}

/**
 * The audio: the core's reading of a WAV file when it can (the CLI's samples; a long file is
 * only opened here and read on each pass), else the browser's decoding, which is more lenient
 * (it reads what a truncated file holds).
 */
async function readInput(audio: AudioPayload): Promise<Input> {
  let wavReaderError = audio.wavReaderError ?? null;
  if (audio.wav && wavReaderError === null) {
    const t0 = performance.now();
    const long = audio.wav instanceof Blob ? await wavBlobOf(audio.wav) : null;
    if (long) return { audio: { kind: 'blob', wav: long }, source: 'wav-reader', wavReaderError: null, readMs: performance.now() - t0 };
    const bytes = audio.wav instanceof ArrayBuffer ? audio.wav : await audio.wav.arrayBuffer();
    try {
      const decoded = api.decode_wav(new Uint8Array(bytes));
      const rate = decoded.sample_rate_hz;
      // An input the core analyses in blocks moves to the full module (inputOf), another memory.
      if (!inBlocks(rate, decoded.frame_count)) {
        return { audio: { kind: 'decoded', decoded }, source: 'wav-reader', wavReaderError: null, readMs: performance.now() - t0 };
      }
      try {
        const pcm = { samples: decoded.samples(), sampleRateHz: rate };
        return { audio: { kind: 'pcm', pcm }, source: 'wav-reader', wavReaderError: null, readMs: performance.now() - t0 };
      } finally {
        decoded.free();
      }
    } catch (e) {
      if (isTrap(e)) throw e;
      wavReaderError = messageOf(e);
      if (!audio.pcm) throw new NeedsPcm(wavReaderError);
    }
  }
  if (audio.pcm) return { audio: { kind: 'pcm', pcm: audio.pcm }, source: 'browser-decoder', wavReaderError, readMs: 0 };
  throw new Error(wavReaderError ?? 'the request holds no audio');
}

/**
 * The input of a request, on the full module when its analysis needs the block analysis (only
 * there): before the request takes any handle, which a move frees.
 */
async function inputOf(audio: AudioPayload): Promise<Input> {
  const input = await readInput(audio);
  const read = input.audio;
  if (read.kind === 'pcm' && inBlocks(read.pcm.sampleRateHz, read.pcm.samples.length)) await useFull();
  return input;
}

/** Seconds of audio the core analyses whole (lipsurf_core::stream::DEFAULT_WHOLE_MAX_S). */
const WHOLE_MAX_S = 1200;

/** Whether the core analyses `frames` samples in blocks; bad input is analysed whole and gets its messages. */
function inBlocks(sampleRateHz: number, frames: number): boolean {
  return sampleRateHz > 0 && frames > sampleRateHz * WHOLE_MAX_S;
}

/** Bytes of a long file read per slice (the next slice is read while this one is analysed). */
const SLICE_BYTES = 2 ** 21;

/**
 * One pass over a long file: its slices read in order, decoded by the core, and handed to
 * `use` in pieces of at most `BLOCK_SAMPLES` mono samples (views of one array reused for every
 * slice: `use` must copy what it keeps). The core refusing a sample (a NaN in a float file)
 * ends the pass as the whole read would have refused the file.
 */
async function eachBlock(wav: WavBlob, use: (samples: Float32Array) => void): Promise<void> {
  const stream = new api.WavStream(wav.head, wav.blob.size);
  try {
    const end = stream.data_offset + stream.data_bytes;
    const read = (at: number) => {
      const bytes = wav.blob.slice(at, Math.min(end, at + SLICE_BYTES)).arrayBuffer();
      bytes.catch(() => undefined); // awaited below; not an unhandled rejection if the pass ends first
      return bytes;
    };
    const out = new Float32Array(stream.max_samples(SLICE_BYTES));
    let next = read(stream.data_offset);
    for (let at = stream.data_offset; at < end; at += SLICE_BYTES) {
      const bytes = await next;
      if (at + SLICE_BYTES < end) next = read(at + SLICE_BYTES);
      let n: number;
      try {
        n = stream.decode_into(new Uint8Array(bytes), out);
      } catch (e) {
        if (isTrap(e)) throw e;
        throw new NeedsPcm(messageOf(e));
      }
      for (let i = 0; i < n; i += BLOCK_SAMPLES) use(out.subarray(i, Math.min(n, i + BLOCK_SAMPLES)));
    }
    if (stream.frames_done !== wav.frames) throw new Error('the file changed while it was read (it holds fewer samples)');
  } finally {
    stream.free();
  }
}

/** Samples copied into WASM memory per call when a long input is analysed block by block. */
const BLOCK_SAMPLES = 1 << 17;

/** The analysis of `audio` and its time (for a long file, the reading of its slices included). */
async function analyse(id: number, audio: Audio, settingsJson: string): Promise<{ result: AnalysisResult; ms: number }> {
  let last = -Infinity;
  const report = (fraction: number) => {
    const now = performance.now();
    if (now - last >= PROGRESS_INTERVAL_MS) {
      last = now;
      post({ type: 'progress', id, fraction });
    }
  };
  const t0 = performance.now();
  if (audio.kind === 'blob') return { result: await analyseBlob(audio.wav, settingsJson, report), ms: performance.now() - t0 };
  if (audio.kind === 'decoded') {
    const result = analyzerFor(settingsJson).analyze_decoded_with_progress(audio.decoded, report);
    return { result, ms: performance.now() - t0 };
  }
  const pcm = audio.pcm;
  const long = analyseInBlocks(pcm, settingsJson, report);
  if (long) return { result: long, ms: performance.now() - t0 };
  const result = analyzerFor(settingsJson).analyze_with_progress(pcm.samples, pcm.sampleRateHz, report);
  return { result, ms: performance.now() - t0 };
}

function blockAnalyzer(settingsJson: string, sampleRateHz: number, n: number): Full.BlockAnalyzer {
  return settingsJson === '' ? new api.BlockAnalyzer(undefined, sampleRateHz, n) : new api.BlockAnalyzer(settingsJson, sampleRateHz, n);
}

/** The share of the progress bar given to gathering a file's samples before its whole analysis. */
const GATHER_SHARE = 0.1;

/**
 * A long file's analysis from its Blob: each of the core's passes reads the file again. An
 * input the core analyses whole (up to its 20 minutes) needs every sample at once: they are
 * gathered from the slices into one array (the file's bytes are still never held whole) and
 * analysed with progress; the array is dropped after.
 */
async function analyseBlob(wav: WavBlob, settingsJson: string, report: (fraction: number) => void): Promise<AnalysisResult> {
  const blocks = blockAnalyzer(settingsJson, wav.sampleRateHz, wav.frames);
  try {
    if (blocks.passes === 2) {
      while (blocks.wants_samples) {
        await eachBlock(wav, (samples) => {
          blocks.push(samples);
          report(blocks.fraction_done);
        });
      }
      return blocks.finish();
    }
  } finally {
    blocks.free();
  }
  const samples = new Float32Array(wav.frames);
  let at = 0;
  await eachBlock(wav, (piece) => {
    samples.set(piece, at);
    at += piece.length;
    report((GATHER_SHARE * at) / wav.frames);
  });
  return analyzerFor(settingsJson).analyze_with_progress(samples, wav.sampleRateHz, (fraction) =>
    report(GATHER_SHARE + (1 - GATHER_SHARE) * fraction),
  );
}

/** The waveform envelope of a long file, read in slices (the same values as `waveformPeaks`). */
async function peaksOfBlob(wav: WavBlob, blockSamples: number): Promise<WaveformPeaks> {
  const size = Math.max(1, Math.floor(blockSamples));
  const blocks = Math.ceil(wav.frames / size);
  const min = new Float32Array(blocks).fill(Infinity);
  const max = new Float32Array(blocks).fill(-Infinity);
  let at = 0;
  await eachBlock(wav, (samples) => {
    for (let i = 0; i < samples.length; ) {
      const b = Math.floor((at + i) / size);
      const end = Math.min(samples.length, (b + 1) * size - at);
      let lo = min[b]!;
      let hi = max[b]!;
      for (; i < end; i++) {
        const v = samples[i]!;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
      min[b] = lo;
      max[b] = hi;
    }
    at += samples.length;
  });
  for (let b = 0; b < blocks; b++) {
    if (!Number.isFinite(min[b]!)) min[b] = 0;
    if (!Number.isFinite(max[b]!)) max[b] = 0;
  }
  return { blockS: size / wav.sampleRateHz, min, max };
}

/**
 * A long input (the core's `passes` is 2) fed to the WASM analysis one block at a time, twice,
 * so WASM memory holds a block rather than the file; `null` for inputs analysed whole.
 */
function analyseInBlocks(pcm: PcmAudio, settingsJson: string, report: (fraction: number) => void): AnalysisResult | null {
  const n = pcm.samples.length;
  if (!inBlocks(pcm.sampleRateHz, n)) return null;
  const blocks = blockAnalyzer(settingsJson, pcm.sampleRateHz, n);
  try {
    if (blocks.passes !== 2) return null;
    while (blocks.wants_samples) {
      for (let at = 0; at < n; at += BLOCK_SAMPLES) {
        blocks.push(pcm.samples.subarray(at, Math.min(n, at + BLOCK_SAMPLES)));
        report(blocks.fraction_done);
      }
    }
    return blocks.finish();
  } finally {
    blocks.free();
  }
}

/** Frees the analyses, prediction and animation of `f` (what a move to the full module rebuilds). */
function freeStages(f: FileState): void {
  f.animation?.free();
  f.prediction?.value.free();
  for (const r of f.analyses.values()) r.free();
}

/** Frees all that `f` holds in WASM memory, its audio included. */
function freeFile(f: FileState | null): void {
  if (!f) return;
  freeStages(f);
  freeAudio(f.audio);
}

function currentResult(f: FileState): AnalysisResult {
  const r = f.analyses.get(f.current);
  if (!r) throw new Error('the loaded file has no analysis');
  return r;
}

/** Brings `f` up to date with `m` and `settings`, re-running only the stages that changed. */
async function animate(
  id: number,
  f: FileState,
  m: LoadedModel,
  settings: TimelineSettingsPatch,
  extra: { analysisMs: number; readMs: number; returnSamples: boolean; fresh: boolean },
): Promise<void> {
  let analysisMs = extra.analysisMs;
  let analysed = extra.fresh;
  // No analysis at all: the worker has just moved to the full module (see useFull).
  if (f.current !== m.analysisSettings || !f.analyses.has(f.current)) {
    if (!f.analyses.has(m.analysisSettings)) {
      const { result, ms } = await analyse(id, f.audio, m.analysisSettings);
      f.analyses.set(m.analysisSettings, result);
      analysisMs = ms;
    }
    f.current = m.analysisSettings;
    f.prediction?.value.free();
    f.prediction = null;
    analysed = true;
  }
  const result = currentResult(f);
  if (result.pulse_count === 0) throw new Error('no voiced speech was found in it (no glottal pulses)');
  const t0 = performance.now();
  if (!f.prediction || f.prediction.model !== m.model || f.prediction.settings !== f.current) {
    f.prediction?.value.free();
    f.prediction = { model: m.model, settings: f.current, value: api.Prediction.predict(result, m.model) };
  }
  const animation = api.Animation.build(result, f.prediction.value, JSON.stringify(settings));
  f.animation?.free();
  f.animation = animation;
  f.modelKey = m.key;
  f.settings = settings;
  const p = f.prediction.value;
  const pulseValues = { jaw: p.jaw(), flare: p.flare(), edges: p.edges(), corners: p.corners() };
  const timeline = timelineColumns(animation);
  const timelineMs = performance.now() - t0;
  // The worker keeps its samples (for other analysis settings); the page gets a copy. A long
  // file has none here: the page decodes it for playback itself.
  const audio = f.audio;
  let samples: PcmAudio | null = null;
  if (extra.returnSamples && f.source === 'wav-reader' && audio.kind !== 'blob') {
    // A decoded file's samples come out of WASM memory as a new array; the worker's own are copied.
    samples = audio.kind === 'decoded' ? pcmOf(audio) : { samples: audio.pcm.samples.slice(), sampleRateHz: audio.pcm.sampleRateHz };
  }
  post({
    type: 'animated',
    id,
    timeline,
    pulseValues,
    modelName: m.model.name,
    analysis: analysed ? columns(result) : null,
    source: f.source,
    wavReaderError: f.wavReaderError,
    samples,
    readMs: extra.readMs,
    analysisMs,
    timelineMs,
  });
}

/** The loaded file's stages as they were, after a move to the full module freed them. */
async function restoreStages(id: number, f: FileState): Promise<void> {
  if (f.animation) return;
  const m = modelFor(f.modelKey);
  if (!f.analyses.has(m.analysisSettings)) f.analyses.set(m.analysisSettings, (await analyse(id, f.audio, m.analysisSettings)).result);
  f.current = m.analysisSettings;
  const result = currentResult(f);
  f.prediction = { model: m.model, settings: f.current, value: api.Prediction.predict(result, m.model) };
  f.animation = api.Animation.build(result, f.prediction.value, JSON.stringify(f.settings));
}

/** The views' data of a model, and the loaded file's track placed on it. */
async function answerModelView(request: ModelViewRequest): Promise<void> {
  if (!modelView || modelView.json !== request.modelJson) {
    const view = new api.ModelView(request.modelJson);
    modelView?.view.free();
    modelView = { json: request.modelJson, view };
  }
  const v = modelView.view;
  const viewColumns = modelViewColumns(v, request.gridNx, request.gridNy);

  let track = null;
  if (request.trackOfLoaded && file) {
    await restoreStages(request.id, file);
    const r = currentResult(file);
    const t_s = r.pulses_t_s();
    const period_s = r.pulses_period_s();
    const xy = v.adapt_track(t_s, period_s, r.pulses_mean_khz(), r.pulses_variance_khz2());
    track = { t_s, period_s, xy, values: v.evaluate_track(xy) };
  }
  post({ type: 'model-view', id: request.id, view: viewColumns, track });
}

async function handle(message: ToWorker): Promise<void> {
  await ready;
  if (needsFull(message)) await useFull();
  switch (message.type) {
    case 'load': {
      // The model after the samples: a move to the full module while a Blob is read frees the
      // handles taken before the await.
      const s = await inputOf(message);
      let m: LoadedModel;
      let analysed: { result: AnalysisResult; ms: number };
      try {
        m = modelFor(message.model);
        analysed = await analyse(message.id, s.audio, m.analysisSettings);
      } catch (e) {
        freeAudio(s.audio);
        throw e;
      }
      const { result, ms } = analysed;
      const next: FileState = {
        audio: s.audio,
        source: s.source,
        wavReaderError: s.wavReaderError,
        analyses: new Map([[m.analysisSettings, result]]),
        current: m.analysisSettings,
        prediction: null,
        animation: null,
        modelKey: message.model,
        settings: message.settings,
      };
      try {
        await animate(message.id, next, m, message.settings, {
          analysisMs: ms,
          readMs: s.readMs,
          returnSamples: message.returnSamples,
          fresh: true,
        });
      } catch (e) {
        freeFile(next);
        throw e;
      }
      freeFile(file);
      file = next;
      break;
    }
    case 'animate': {
      if (!file) throw new Error('no file is loaded');
      await animate(message.id, file, modelFor(message.model), message.settings, {
        analysisMs: 0,
        readMs: 0,
        returnSamples: false,
        fresh: false,
      });
      break;
    }
    case 'analyze': {
      const s = await inputOf(message);
      let analysed: { result: AnalysisResult; ms: number };
      try {
        analysed = await analyse(message.id, s.audio, '');
      } finally {
        freeAudio(s.audio);
      }
      const { result, ms } = analysed;
      try {
        post({
          type: 'analysed',
          id: message.id,
          analysis: columns(result),
          source: s.source,
          wavReaderError: s.wavReaderError,
          analysisMs: ms,
        });
      } finally {
        result.free();
      }
      break;
    }
    case 'model-view':
      await answerModelView(message);
      break;
    case 'peaks': {
      if (!file) throw new Error('no file is loaded');
      const audio = file.audio;
      let peaks;
      if (audio.kind === 'blob') peaks = await peaksOfBlob(audio.wav, message.blockSamples);
      else {
        const pcm = pcmOf(audio);
        peaks = waveformPeaks(pcm.samples, pcm.sampleRateHz, message.blockSamples);
      }
      post({ type: 'peaks', id: message.id, peaks });
      break;
    }
    case 'export': {
      if (file) await restoreStages(message.id, file);
      if (!file?.animation || !file.prediction) throw new Error('no timeline to export');
      const text = file.animation.export(currentResult(file), file.prediction.value, message.format, message.soundFile);
      post({
        type: 'exported',
        id: message.id,
        text,
        mime: api.export_mime_type(message.format),
        extension: api.export_extension(message.format),
      });
      break;
    }
    case 'sprite-sheet': {
      if (file) await restoreStages(message.id, file);
      if (!file?.animation) throw new Error('no timeline to draw');
      const sheet = file.animation.sprite_sheet(message.framePx, message.image);
      try {
        const png = sheet.png();
        post({ type: 'sprite-sheet', id: message.id, png: png.buffer as ArrayBuffer, indexJson: sheet.index_json });
      } finally {
        sheet.free();
      }
      break;
    }
    default:
      assertNever(message);
  }
}

/** The warm-up's input: a synthetic 'aa' at the rate most dialogue files have. */
const WARM_RATE_HZ = 44_100;
/**
 * Long enough for the analysis' hot functions to be marked for optimisation while it runs;
 * their optimised code serves their next call (a file's). Measured in Node on the lite module,
 * first analysis of the 60 s file: 151 ms with no warm-up, 88 ms after 2 s, 54–69 ms after 4 s.
 */
const WARM_SECONDS = 4;

/**
 * Runs a file's stages once on a synthetic vowel right after start-up, queued like a request:
 * the WAV reader, the analysis, the built-in model's prediction and the timeline. The browser
 * compiles WebAssembly functions in tiers (a quick baseline compile on first call, optimised
 * code once they have run for a while), so without this the page's first file paid for it:
 * on the 60 s bench file its analysis took 198 ms against 86 ms for later ones (load 5 on 2
 * cores). The results are thrown away; the analyser and the built-in model stay cached for
 * the first file.
 */
function warmUp(): void {
  try {
    const wav = monoWav(syntheticVowel([730, 1090, 2440], WARM_SECONDS, WARM_RATE_HZ), WARM_RATE_HZ, 'pcm16');
    const decoded = api.decode_wav(new Uint8Array(wav));
    const m = modelFor(null);
    let result;
    try {
      result = analyzerFor(m.analysisSettings).analyze_decoded_with_progress(decoded, () => undefined);
    } finally {
      decoded.free();
    }
    const prediction = api.Prediction.predict(result, m.model);
    api.Animation.build(result, prediction, '{}').free();
    prediction.free();
    result.free();
  } catch (e) {
    // What ran is compiled all the same; a file's own request reports any real failure.
    console.warn(`analysis worker warm-up: ${messageOf(e)}`);
  }
}

/** The request being handled and those before it: each starts when the one before has ended. */
let queue: Promise<void> = Promise.resolve();

self.onmessage = (event: MessageEvent<ToWorker | InitMessage>) => {
  const message = event.data;
  if (message.type === 'init') {
    startInit(message.module instanceof WebAssembly.Module ? message.module : null);
    return;
  }
  queue = queue.then(() =>
    handle(message).catch((e: unknown) => {
      const fatal = isTrap(e);
      const text = fatal ? `internal error in the analysis module (${messageOf(e)})` : messageOf(e);
      post({ type: 'error', id: message.id, message: text, fatal, needsPcm: e instanceof NeedsPcm });
    }),
  );
};
