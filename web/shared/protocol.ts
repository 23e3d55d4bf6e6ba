// The one message protocol between the page (web/ui/lipsurf.ts) and the lipsurf worker
// (web/worker/lipsurf.worker.ts), and the column-oriented data it carries. Every message has
// a `type` tag; both sides handle them with an exhaustive switch (see `assertNever`), and each
// request type has exactly one reply type (`ReplyTo`), so a caller gets a typed answer.
//
// The worker keeps the loaded file's analysis, so `animate` with another model or other
// settings re-runs only the stages it touches; `analyze` and `model-view` leave it alone.

import type { WavHeader } from './audio.ts';

/** Segment kinds in the order of the WASM facade's codes (0, 1, 2). */
export const SEGMENT_KINDS = ['silence', 'voiced', 'unvoiced'] as const;
export type SegmentKind = (typeof SEGMENT_KINDS)[number];

/** One typed array per pulse field, named as in the CLI's JSON (`pulses[i].t_s` ↔ `t_s[i]`). */
export interface PulseColumns {
  /** Start (epoch) of each pulse, seconds. */
  t_s: Float64Array;
  period_s: Float64Array;
  f0_hz: Float64Array;
  mean_khz: Float64Array;
  variance_khz2: Float64Array;
}

export interface SegmentColumns {
  start_s: Float64Array;
  end_s: Float64Array;
  /** Index into `SEGMENT_KINDS`. */
  kind: Uint8Array;
}

/** What the analysis found in one input: the CLI's document, column by column. */
export interface AnalysisColumns {
  sample_rate_hz: number;
  duration_s: number;
  pulses: PulseColumns;
  segments: SegmentColumns;
}

/** Mono samples and their rate. */
export interface PcmAudio {
  samples: Float32Array;
  sampleRateHz: number;
}

/**
 * Where the analysed samples came from: the core's own WAV reader (the CLI's samples
 * exactly) or the browser's decoder (any format it knows).
 */
export type SampleSource = 'wav-reader' | 'browser-decoder';

/** Per-block minimum and maximum of the samples: the waveform at a coarse, fixed resolution. */
export interface WaveformPeaks {
  /** Seconds per block. */
  blockS: number;
  min: Float32Array;
  max: Float32Array;
}

/** The timeline settings the page exposes (a subset of the core's `TimelineSettings`). */
export interface TimelineSettingsPatch {
  /** Frames per second, 12–120. */
  fps?: number;
  /** σ of the zero-phase Gaussian, seconds (0 = off). */
  smoothing_s?: number;
  /** Silences shorter than this are bridged; longer ones close the mouth. */
  short_silence_s?: number;
  /** Speech shorter than this does not move the mouth. */
  min_speech_s?: number;
  /** Close the lips for b, m, p found in the audio. */
  detect_closures?: boolean;
}

/** The text exports, by the CLI's names. */
export const TEXT_EXPORTS = ['json', 'csv', 'rhubarb-tsv', 'rhubarb-json', 'rhubarb-xml', 'dat'] as const;
export type TextExportFormat = (typeof TEXT_EXPORTS)[number];

/** The animation frames and the spans that shaped them, column by column. */
export interface TimelineColumns {
  fps: number;
  duration_s: number;
  /** End of the last frame (≥ duration_s). */
  end_s: number;
  /** Frame k is shown from t_s[k] = k / fps to (k + 1) / fps. */
  t_s: Float64Array;
  jaw: Float32Array;
  flare: Float32Array;
  edges: Float32Array;
  corners: Float32Array;
  /** How far a closure holds the lips shut in each frame (0‥1). */
  closure: Float32Array;
  closures: { start_s: Float64Array; end_s: Float64Array; /** 1 detected, 0 marker */ detected: Uint8Array };
  utterances: { start_s: Float64Array; end_s: Float64Array };
}

/** The model's mouth values per pulse (same order as the analysis' pulses). */
export interface PulseValues {
  jaw: Float32Array;
  flare: Float32Array;
  edges: Float32Array;
  corners: Float32Array;
}

/** What a model choice is: null for the built-in model, else a lipsurf-model document. */
export type ModelJson = string | null;

/** What the views draw of a model (the WASM facade's `ModelView`), column by column. */
export interface ModelViewColumns {
  name: string;
  /** Training sound ids in document order; the per-sound arrays follow it. */
  soundIds: string[];
  /** Cluster centre per sound, interleaved mean_khz, variance_khz2. */
  soundCenters: Float64Array;
  /** Cluster spread (σ) per sound, interleaved. */
  soundSpreads: Float64Array;
  /** Mouth values per sound, four each (jaw, flare, edges, corners). */
  soundValues: Float32Array;
  /** Representative points of every cluster, interleaved mean_khz, variance_khz2. */
  clusterPoints: Float64Array;
  /** Index into soundIds of each cluster point. */
  clusterPointSounds: Uint8Array;
  /** Triangulation vertices, interleaved; data points and the frame on R's boundary. */
  vertices: Float64Array;
  /** 1 for a data vertex, 0 for a frame vertex. */
  vertexIsData: Uint8Array;
  /** Triangles as vertex index triples. */
  triangles: Uint32Array;
  /** The moment space R: mean_min_khz, mean_max_khz, variance_min_khz2, variance_max_khz2. */
  rect: Float64Array;
  /** The surfaces over R: four planes of nx × ny cell-centre values, rows from the lowest variance up. */
  grid: { nx: number; ny: number; planes: Float32Array };
}

/** A file's pulses as the model reads them (after speaker adaptation) and the surface values there. */
export interface SurfaceTrack {
  t_s: Float64Array;
  period_s: Float64Array;
  /** Adapted positions, interleaved mean_khz, variance_khz2 (NaN where a moment was not finite). */
  xy: Float64Array;
  /** Surface values per pulse, four each (NaN where the position is NaN). */
  values: Float32Array;
}

/** What the protocol needs of a Blob (a File is one; this realm-neutral module has no DOM types). */
export interface BlobLike {
  readonly size: number;
  arrayBuffer(): Promise<ArrayBuffer>;
}

/**
 * A WAV file holding more than `STREAM_MIN_S` seconds of audio in more than `STREAM_MIN_BYTES`
 * is read by the worker in slices (it keeps the Blob, a dropped File is on disk, and never holds
 * the file's bytes or samples whole; each analysis pass and the waveform read the Blob again)
 * and the page decodes its playback audio itself. Shorter files are read whole, once: one
 * read and one decode is the quicker way for the clips whose drop-to-ready time counts.
 */
export const STREAM_MIN_S = 120;
export const STREAM_MIN_BYTES = 2 ** 20;

/** Whether a WAV file of `fileBytes` with `frames` samples at `sampleRateHz` is read in slices. */
export function readsInSlices(fileBytes: number, frames: number, sampleRateHz: number): boolean {
  return fileBytes > STREAM_MIN_BYTES && sampleRateHz > 0 && frames / sampleRateHz > STREAM_MIN_S;
}

/**
 * Whether a WAV file of `fileBytes` with the `fmt ` chunk `header` may be read in slices: the
 * most frames its bytes hold at the header's sample size (every byte counted as a sample, so
 * never fewer than the file has) last over `STREAM_MIN_S`. False: it is read whole.
 */
export function mayReadInSlices(fileBytes: number, header: WavHeader | null): boolean {
  const frameBytes = header ? header.channels * Math.ceil(header.bitsPerSample / 8) : 0;
  return header !== null && frameBytes > 0 && readsInSlices(fileBytes, fileBytes / frameBytes, header.sampleRateHz);
}

/** The audio of a request: WAV bytes (read by the core's WAV reader first) and/or decoded mono samples. */
export interface AudioPayload {
  /** The file's bytes when it looks like a WAV file; a Blob is read in the worker, off the page's thread. */
  wav: BlobLike | ArrayBuffer | null;
  /** Browser-decoded mono audio; used when `wav` is null or the core cannot read it. */
  pcm: PcmAudio | null;
  /** Why the core's WAV reader refused this file on an earlier try (kept for the answer). */
  wavReaderError?: string | null;
}

// ---------------------------------------------------------------- page → worker

/** Analyse a file and build its animation; the worker keeps it as the loaded file. */
export type LoadRequest = {
  type: 'load';
  id: number;
  model: ModelJson;
  settings: TimelineSettingsPatch;
  /**
   * Send back the core's mono samples of a WAV file it read (a mono file's samples are its
   * playback audio: the page then needs no second decoding). Not for a file read in slices
   * (`STREAM_MIN_S`): the worker holds no samples of it, and the page decodes it itself.
   */
  returnSamples: boolean;
} & AudioPayload;

/** Re-animate the loaded file with another model or other settings. */
export type AnimateRequest = { type: 'animate'; id: number; model: ModelJson; settings: TimelineSettingsPatch };

/** Analyse audio with the default analysis settings, leaving the loaded file alone (the CLI's contract). */
export type AnalyzeRequest = { type: 'analyze'; id: number } & AudioPayload;

/** The model's view data, and optionally a track placed on it. */
export type ModelViewRequest = {
  type: 'model-view';
  id: number;
  /** A lipsurf-model document, or null for the built-in model. */
  modelJson: ModelJson;
  gridNx: number;
  gridNy: number;
  /** The loaded file's pulses are placed on the model (no need to send them back). */
  trackOfLoaded: boolean;
};

/** The loaded file's waveform envelope (asked for after the animation is ready: views are lazy). */
export type PeaksRequest = { type: 'peaks'; id: number; blockSamples: number };

/** The loaded file's timeline in one of the text formats. */
export type ExportRequest = { type: 'export'; id: number; format: TextExportFormat; soundFile: string };

/** Every frame of the loaded timeline in one PNG grid. */
export type SpriteSheetRequest = { type: 'sprite-sheet'; id: number; framePx: number; image: string };

export type ToWorker =
  | LoadRequest
  | AnimateRequest
  | AnalyzeRequest
  | ModelViewRequest
  | PeaksRequest
  | ExportRequest
  | SpriteSheetRequest;

/**
 * The first message to a new worker: the WASM module the page compiled (a
 * `WebAssembly.Module`, typed loosely here because this realm has no WebAssembly types), so
 * the module is fetched and compiled once per page; null makes the worker fetch it itself.
 */
export type InitMessage = { type: 'init'; module: object | null };

// ---------------------------------------------------------------- worker → page

export interface Animated {
  timeline: TimelineColumns;
  pulseValues: PulseValues;
  modelName: string;
  /** Set when the file was (re-)analysed for this answer (a new file, or a model with other analysis settings). */
  analysis: AnalysisColumns | null;
  source: SampleSource;
  wavReaderError: string | null;
  /**
   * The core's mono samples of the file (load with `returnSamples`, read by the WAV reader
   * only; null for a file read in slices, see `STREAM_MIN_S`).
   */
  samples: PcmAudio | null;
  /** Time spent reading the WAV file in the worker (0 when it came decoded). */
  readMs: number;
  /** Time spent in the WASM analysis alone, when it ran. */
  analysisMs: number;
  /** Time spent predicting and building the timeline. */
  timelineMs: number;
}

export type AnimatedReply = { type: 'animated'; id: number } & Animated;

export type AnalysedReply = {
  type: 'analysed';
  id: number;
  analysis: AnalysisColumns;
  source: SampleSource;
  wavReaderError: string | null;
  analysisMs: number;
};

export type PeaksReply = { type: 'peaks'; id: number; peaks: WaveformPeaks };

export type ModelViewReply = { type: 'model-view'; id: number; view: ModelViewColumns; track: SurfaceTrack | null };

export type ExportedReply = { type: 'exported'; id: number; text: string; mime: string; extension: string };

export type SpriteSheetReply = { type: 'sprite-sheet'; id: number; png: ArrayBuffer; indexJson: string };

export type ErrorReply = {
  type: 'error';
  /** The request that failed, or null when the worker itself could not start. */
  id: number | null;
  message: string;
  /**
   * The WASM instance trapped (a panic aborts it) and cannot be trusted again: the page
   * must replace the worker.
   */
  fatal: boolean;
  /** The core's WAV reader refused the bytes and no decoded samples came with them: send `pcm`. */
  needsPcm: boolean;
};

export type FromWorker =
  | { type: 'ready' }
  | { type: 'progress'; id: number; fraction: number }
  | AnimatedReply
  | AnalysedReply
  | ModelViewReply
  | PeaksReply
  | ExportedReply
  | SpriteSheetReply
  | ErrorReply;

/** The successful answer to each request type. */
export interface Replies {
  load: AnimatedReply;
  animate: AnimatedReply;
  analyze: AnalysedReply;
  'model-view': ModelViewReply;
  peaks: PeaksReply;
  export: ExportedReply;
  'sprite-sheet': SpriteSheetReply;
}
export type ReplyTo<R extends ToWorker> = Replies[R['type']];

/** The reply type that answers `request` (a reply of another type is a protocol error). */
export const REPLY_TYPE: { [K in ToWorker['type']]: Replies[K]['type'] } = {
  load: 'animated',
  animate: 'animated',
  analyze: 'analysed',
  'model-view': 'model-view',
  peaks: 'peaks',
  export: 'exported',
  'sprite-sheet': 'sprite-sheet',
};

// ---------------------------------------------------------------- transfer lists

function analysisBuffers(a: AnalysisColumns, out: ArrayBufferLike[]): void {
  const p = a.pulses;
  out.push(p.t_s.buffer, p.period_s.buffer, p.f0_hz.buffer, p.mean_khz.buffer, p.variance_khz2.buffer);
  out.push(a.segments.start_s.buffer, a.segments.end_s.buffer, a.segments.kind.buffer);
}

function timelineBuffers(t: TimelineColumns, out: ArrayBufferLike[]): void {
  out.push(t.t_s.buffer, t.jaw.buffer, t.flare.buffer, t.edges.buffer, t.corners.buffer, t.closure.buffer);
  out.push(t.closures.start_s.buffer, t.closures.end_s.buffer, t.closures.detected.buffer);
  out.push(t.utterances.start_s.buffer, t.utterances.end_s.buffer);
}

function modelViewBuffers(m: ModelViewReply, out: ArrayBufferLike[]): void {
  const v = m.view;
  out.push(v.soundCenters.buffer, v.soundSpreads.buffer, v.soundValues.buffer, v.clusterPoints.buffer);
  out.push(v.clusterPointSounds.buffer, v.vertices.buffer, v.vertexIsData.buffer, v.triangles.buffer);
  out.push(v.rect.buffer, v.grid.planes.buffer);
  const t = m.track;
  if (t) out.push(t.t_s.buffer, t.period_s.buffer, t.xy.buffer, t.values.buffer);
}

/** Transferable buffers of a message, so big arrays move instead of being copied. */
export function transferablesOf(message: ToWorker | FromWorker): ArrayBuffer[] {
  const buffers: ArrayBufferLike[] = [];
  switch (message.type) {
    case 'load':
    case 'analyze':
      if (message.wav instanceof ArrayBuffer) buffers.push(message.wav);
      if (message.pcm) buffers.push(message.pcm.samples.buffer);
      break;
    case 'animated': {
      timelineBuffers(message.timeline, buffers);
      const v = message.pulseValues;
      buffers.push(v.jaw.buffer, v.flare.buffer, v.edges.buffer, v.corners.buffer);
      if (message.analysis) analysisBuffers(message.analysis, buffers);
      if (message.samples) buffers.push(message.samples.samples.buffer);
      break;
    }
    case 'analysed':
      analysisBuffers(message.analysis, buffers);
      break;
    case 'model-view':
      if ('view' in message) modelViewBuffers(message, buffers);
      break;
    case 'sprite-sheet':
      if ('png' in message) buffers.push(message.png);
      break;
    case 'peaks':
      if ('peaks' in message) buffers.push(message.peaks.min.buffer, message.peaks.max.buffer);
      break;
    case 'animate':
    case 'export':
    case 'exported':
    case 'ready':
    case 'progress':
    case 'error':
      break;
    default:
      assertNever(message);
  }
  // A buffer may only be listed once, and a SharedArrayBuffer cannot be transferred.
  return [...new Set(buffers)].filter((b): b is ArrayBuffer => b instanceof ArrayBuffer);
}

/** Compile-time exhaustiveness check for switches over a discriminated union. */
export function assertNever(value: never): never {
  throw new Error(`unexpected message: ${JSON.stringify(value)}`);
}

// ---------------------------------------------------------------- helpers on the data

/** Number of segments of each kind. Unknown codes are counted nowhere. */
export function segmentCounts(kind: Uint8Array): Record<SegmentKind, number> {
  const counts: Record<SegmentKind, number> = { silence: 0, voiced: 0, unvoiced: 0 };
  for (const code of kind) {
    const name = SEGMENT_KINDS[code];
    if (name !== undefined) counts[name] += 1;
  }
  return counts;
}

/** Total seconds covered by segments of each kind. */
export function segmentSeconds(segments: SegmentColumns): Record<SegmentKind, number> {
  const seconds: Record<SegmentKind, number> = { silence: 0, voiced: 0, unvoiced: 0 };
  segments.kind.forEach((code, i) => {
    const name = SEGMENT_KINDS[code];
    if (name !== undefined) seconds[name] += (segments.end_s[i] ?? 0) - (segments.start_s[i] ?? 0);
  });
  return seconds;
}

/** Mouth parameters in the core's order and ranges (jaw 0‥1, the others −1‥1). */
export interface MouthParams {
  jaw: number;
  flare: number;
  edges: number;
  corners: number;
}

/** Index of the frame on screen at `t_s` (the core's `Timeline::frame_index_at`). */
export function frameIndexAt(timeline: Pick<TimelineColumns, 'fps' | 't_s'>, t_s: number): number {
  const last = Math.max(0, timeline.t_s.length - 1);
  if (!(t_s > 0)) return 0;
  return Math.min(last, Math.floor(t_s * timeline.fps + 1e-9));
}

/** Writes frame `k`'s mouth into `out` (no allocation: the playback loop calls it every frame). */
export function frameParamsInto(timeline: TimelineColumns, k: number, out: MouthParams): MouthParams {
  out.jaw = timeline.jaw[k] ?? 0;
  out.flare = timeline.flare[k] ?? 0;
  out.edges = timeline.edges[k] ?? 0;
  out.corners = timeline.corners[k] ?? 0;
  return out;
}

/** The mouth at `t_s`: the frame on screen then (frames are held, as an animator's export shows them). */
export function paramsAt(timeline: TimelineColumns, t_s: number): MouthParams {
  return frameParamsInto(timeline, frameIndexAt(timeline, t_s), { jaw: 0, flare: 0, edges: 0, corners: 0 });
}

/** Samples per block of WaveformPeaks (5.8 ms at 44.1 kHz; a 10-min file gives 100 k blocks). */
export const PEAK_BLOCK_SAMPLES = 256;

/** Min/max per block of `blockSamples` samples (the last block may be shorter). */
export function waveformPeaks(
  samples: ArrayLike<number>,
  sampleRateHz: number,
  blockSamples = PEAK_BLOCK_SAMPLES,
): WaveformPeaks {
  const size = Math.max(1, Math.floor(blockSamples));
  const blocks = Math.ceil(samples.length / size);
  const peaks = { blockS: sampleRateHz > 0 ? size / sampleRateHz : 0, min: new Float32Array(blocks), max: new Float32Array(blocks) };
  peaksInto(samples, size, 0, blocks, peaks);
  return peaks;
}

/** Fills blocks [first, last) of `peaks` from `samples`. */
export function peaksInto(samples: ArrayLike<number>, size: number, first: number, last: number, peaks: WaveformPeaks): void {
  for (let b = first; b < last; b++) {
    let lo = Infinity;
    let hi = -Infinity;
    const end = Math.min(samples.length, (b + 1) * size);
    for (let i = b * size; i < end; i++) {
      const v = samples[i]!;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    peaks.min[b] = Number.isFinite(lo) ? lo : 0;
    peaks.max[b] = Number.isFinite(hi) ? hi : 0;
  }
}
