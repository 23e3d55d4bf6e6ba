// The lipsurf worker: the page's only worker and its only WASM instance besides the mouth
// renderer's. It loads the facade once at start-up (the page spawns it at load, not at the
// drop), reads WAV files itself (a Blob travels without a copy, the bytes are read here, off
// the page's thread), analyses once per file and analysis settings, then predicts, builds
// timelines and exports from what it keeps, so a change of model or settings re-runs only the
// stages it touches. A failed load leaves the previous file's state untouched.
//
// Two builds of the facade: the first-load module (lipsurf_wasm_lite: WAV reading, analysis,
// the built-in model, timelines, model views), which the page compiles at start-up, and the
// full one (model files, exports, sprite sheets), fetched the first time a request needs it.
// The worker then moves to the full module: it frees the first one's handles and rebuilds the
// loaded file's stages from the samples it keeps, so every handle comes from one instance.

import initLite, * as lite from '../pkg/lipsurf_wasm_lite.js';
import type * as Full from '../pkg/lipsurf_wasm.js';
import type { AnalysisResult, Analyzer, Animation, Model, ModelView, Prediction } from '../pkg/lipsurf_wasm.js';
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
} from '../shared/protocol.ts';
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
 * called after `useFull()`, which swaps this for the full module.
 */
let api = lite as unknown as typeof Full;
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
  .then((module) => initLite({ module_or_path: module ?? new URL('../pkg/lipsurf_wasm_lite_bg.wasm', import.meta.url) }))
  .then((instance) => {
    wasmMemories.push(instance.memory);
  });
ready.then(
  () => post({ type: 'ready' }),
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

/** The loaded file: its samples, its analyses (one per analysis settings), and the stages after them. */
interface FileState {
  pcm: PcmAudio;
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
 * loaded file keeps only its samples and settings, so its stages are rebuilt on the full one.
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
      freeFile(file);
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

interface Samples {
  pcm: PcmAudio;
  source: SampleSource;
  wavReaderError: string | null;
  readMs: number;
}

/**
 * The samples: the core's reading of a WAV file when it can (the CLI's samples), else the
 * browser's decoding, which is more lenient (it reads what a truncated file holds).
 */
async function samplesOf(audio: AudioPayload): Promise<Samples> {
  let wavReaderError = audio.wavReaderError ?? null;
  if (audio.wav && wavReaderError === null) {
    const t0 = performance.now();
    const bytes = audio.wav instanceof ArrayBuffer ? audio.wav : await audio.wav.arrayBuffer();
    try {
      const decoded = api.decode_wav(new Uint8Array(bytes));
      try {
        const pcm = { samples: decoded.samples(), sampleRateHz: decoded.sample_rate_hz };
        return { pcm, source: 'wav-reader', wavReaderError: null, readMs: performance.now() - t0 };
      } finally {
        decoded.free();
      }
    } catch (e) {
      if (isTrap(e)) throw e;
      wavReaderError = messageOf(e);
      if (!audio.pcm) throw new NeedsPcm(wavReaderError);
    }
  }
  if (audio.pcm) return { pcm: audio.pcm, source: 'browser-decoder', wavReaderError, readMs: 0 };
  throw new Error(wavReaderError ?? 'the request holds no audio');
}

/** Samples copied into WASM memory per call when a long input is analysed block by block. */
const BLOCK_SAMPLES = 1 << 17;

function analyse(id: number, pcm: PcmAudio, settingsJson: string): { result: AnalysisResult; ms: number } {
  let last = -Infinity;
  const report = (fraction: number) => {
    const now = performance.now();
    if (now - last >= PROGRESS_INTERVAL_MS) {
      last = now;
      post({ type: 'progress', id, fraction });
    }
  };
  const t0 = performance.now();
  const long = analyseInBlocks(pcm, settingsJson, report);
  if (long) return { result: long, ms: performance.now() - t0 };
  const result = analyzerFor(settingsJson).analyze_with_progress(pcm.samples, pcm.sampleRateHz, report);
  return { result, ms: performance.now() - t0 };
}

/**
 * A long input (the core's `passes` is 2) fed to the WASM analysis one block at a time, twice,
 * so WASM memory holds a block rather than the file; `null` for inputs analysed whole.
 */
function analyseInBlocks(pcm: PcmAudio, settingsJson: string, report: (fraction: number) => void): AnalysisResult | null {
  const n = pcm.samples.length;
  // Under a minute is always analysed whole (the core's blocks start beyond 20 minutes by
  // default); bad input then gets the whole analysis' own messages.
  if (!(pcm.sampleRateHz > 0) || n <= pcm.sampleRateHz * 60) return null;
  const blocks =
    settingsJson === ''
      ? new api.BlockAnalyzer(undefined, pcm.sampleRateHz, n)
      : new api.BlockAnalyzer(settingsJson, pcm.sampleRateHz, n);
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

function freeFile(f: FileState | null): void {
  if (!f) return;
  f.animation?.free();
  f.prediction?.value.free();
  for (const r of f.analyses.values()) r.free();
}

function currentResult(f: FileState): AnalysisResult {
  const r = f.analyses.get(f.current);
  if (!r) throw new Error('the loaded file has no analysis');
  return r;
}

/** Brings `f` up to date with `m` and `settings`, re-running only the stages that changed. */
function animate(
  id: number,
  f: FileState,
  m: LoadedModel,
  settings: TimelineSettingsPatch,
  extra: { analysisMs: number; readMs: number; returnSamples: boolean; fresh: boolean },
): void {
  let analysisMs = extra.analysisMs;
  let analysed = extra.fresh;
  // No analysis at all: the worker has just moved to the full module (see useFull).
  if (f.current !== m.analysisSettings || !f.analyses.has(f.current)) {
    if (!f.analyses.has(m.analysisSettings)) {
      const { result, ms } = analyse(id, f.pcm, m.analysisSettings);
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
  // The worker keeps its samples (for other analysis settings); the page gets a copy.
  const samples =
    extra.returnSamples && f.source === 'wav-reader'
      ? { samples: f.pcm.samples.slice(), sampleRateHz: f.pcm.sampleRateHz }
      : null;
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
function restoreStages(id: number, f: FileState): void {
  if (f.animation) return;
  const m = modelFor(f.modelKey);
  if (!f.analyses.has(m.analysisSettings)) f.analyses.set(m.analysisSettings, analyse(id, f.pcm, m.analysisSettings).result);
  f.current = m.analysisSettings;
  const result = currentResult(f);
  f.prediction = { model: m.model, settings: f.current, value: api.Prediction.predict(result, m.model) };
  f.animation = api.Animation.build(result, f.prediction.value, JSON.stringify(f.settings));
}

/** The views' data of a model, and the loaded file's track placed on it. */
function answerModelView(request: ModelViewRequest): void {
  if (!modelView || modelView.json !== request.modelJson) {
    const view = new api.ModelView(request.modelJson);
    modelView?.view.free();
    modelView = { json: request.modelJson, view };
  }
  const v = modelView.view;
  const viewColumns = modelViewColumns(v, request.gridNx, request.gridNy);

  let track = null;
  if (request.trackOfLoaded && file) {
    restoreStages(request.id, file);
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
      const s = await samplesOf(message);
      const m = modelFor(message.model);
      const { result, ms } = analyse(message.id, s.pcm, m.analysisSettings);
      const next: FileState = {
        pcm: s.pcm,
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
        animate(message.id, next, m, message.settings, {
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
      animate(message.id, file, modelFor(message.model), message.settings, {
        analysisMs: 0,
        readMs: 0,
        returnSamples: false,
        fresh: false,
      });
      break;
    }
    case 'analyze': {
      const s = await samplesOf(message);
      const { result, ms } = analyse(message.id, s.pcm, '');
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
      answerModelView(message);
      break;
    case 'peaks': {
      if (!file) throw new Error('no file is loaded');
      post({ type: 'peaks', id: message.id, peaks: waveformPeaks(file.pcm.samples, file.pcm.sampleRateHz, message.blockSamples) });
      break;
    }
    case 'export': {
      if (file) restoreStages(message.id, file);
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
      if (file) restoreStages(message.id, file);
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

self.onmessage = (event: MessageEvent<ToWorker | InitMessage>) => {
  const message = event.data;
  if (message.type === 'init') {
    startInit(message.module instanceof WebAssembly.Module ? message.module : null);
    return;
  }
  handle(message).catch((e: unknown) => {
    const fatal = isTrap(e);
    const text = fatal ? `internal error in the analysis module (${messageOf(e)})` : messageOf(e);
    post({ type: 'error', id: message.id, message: text, fatal, needsPcm: e instanceof NeedsPcm });
  });
};
