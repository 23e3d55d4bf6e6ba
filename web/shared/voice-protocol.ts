// Messages between the Train/Live pages and the voice worker (web/worker/voice.worker.ts).
//
// The microphone's samples do not pass through here: the page gives the worker one end of a
// MessageChannel whose other end the capture worklet writes to (shared/capture-ring.ts).
// Every request carries an id; its answer (or an 'error') carries the same id.

import type { ModelViewColumns } from './protocol.ts';

export type { ModelViewColumns };

/**
 * A MessagePort as far as this realm-neutral module needs it (the DOM's MessagePort is not
 * in every realm's lib; the pages and the worker pass real ports).
 */
export interface VoicePort {
  postMessage(message: unknown, transfer?: object[]): void;
}

/** Per-take pulses for the moment plane, and what the trainer thinks of the take. */
export interface TakeSummary {
  /** The worker's trainer id of the take. */
  takeId: number;
  sound: string;
  duration_s: number;
  t_s: Float64Array;
  period_s: Float64Array;
  mean_khz: Float64Array;
  variance_khz2: Float64Array;
  /** Pulse index range of the steady part the trainer uses ([-1, -1] when none). */
  steady: [number, number];
  /** Why the take cannot be used, in words; null for a usable take. */
  problem: string | null;
}

/** The trainer's report (core/wasm/src/train.rs `report_json`). */
export interface TrainReportJson {
  takes: { sound: string; source: string; number: number; pulses: number; steady_s: number; unusable: string | null }[];
  sounds: {
    sound: string;
    takes_used: number;
    pulses_used: number;
    pulses_dropped: number;
    points: number;
    center: [number, number];
    spread: [number, number];
    overlaps: { sound: string; fraction: number }[];
  }[];
  warnings: string[];
}

export type ToVoiceWorker =
  /** Start analysing a microphone stream whose blocks arrive on `port`, through a model (null: built-in). */
  | { type: 'open-stream'; id: number; port: VoicePort; sampleRateHz: number; modelJson: string | null }
  | { type: 'close-stream'; id: number }
  /** Use another model for the open stream (the stream's speaker statistics start over). */
  | { type: 'set-model'; id: number; modelJson: string | null }
  /**
   * Keep the stream's samples from now on. The answer ('recorded') comes when the recording
   * ends: after `maxSeconds`, after `silenceStop_s` of silence following voice (0: never), or on 'record-stop'.
   */
  | { type: 'record-start'; id: number; maxSeconds: number; silenceStop_s: number; sound: string | null; source: string }
  | { type: 'record-stop'; id: number }
  /** Analyse samples as a take (a restored session's takes come in this way). */
  | { type: 'add-take'; id: number; sound: string; samples: Float32Array; sampleRateHz: number; source: string }
  | { type: 'remove-take'; id: number; takeId: number }
  /** Build a model from every take held, in the order they were added. */
  | { type: 'train'; id: number; name: string }
  /** Check a lipsurf-model document through the facade. */
  | { type: 'validate-model'; id: number; json: string }
  | { type: 'model-view'; id: number; modelJson: string | null; gridNx: number; gridNy: number }
  /** A copy of a model with one parameter-table row changed. */
  | { type: 'edit-params'; id: number; modelJson: string; sound: string; values: [number, number, number, number] };

/** Numbers per pulse row in 'live' messages (t, period, f0, mean, variance, adapted mean/variance, 4 raw, 4 smoothed). */
export const LIVE_FIELDS = 15;

/** Fields of one live pulse row, by name. */
export const LIVE_ROW = {
  t_s: 0,
  period_s: 1,
  f0_hz: 2,
  mean_khz: 3,
  variance_khz2: 4,
  adaptedMean_khz: 5,
  adaptedVariance_khz2: 6,
  raw: 7,
  smoothed: 11,
} as const;

export type FromVoiceWorker =
  | { type: 'ready' }
  | { type: 'error'; id: number | null; message: string }
  /** The answer to open-stream, close-stream, set-model, record-stop, remove-take. */
  | { type: 'ok'; id: number }
  /**
   * What the stream did since the last message: new pulse rows (LIVE_FIELDS each), the
   * smoothed mouth now, the loudest block level (dBFS), and for the latency measurement the
   * AudioContext time at which the sample completing each pulse entered the worklet.
   */
  | {
      type: 'live';
      rows: Float64Array;
      count: number;
      /** During a training take: its pulses as the trainer's analysis sees them (same row layout). */
      takeRows: Float64Array;
      takeCount: number;
      enteredAt_s: Float64Array;
      mouth: [number, number, number, number];
      levelDbfs: number;
      voiced: boolean;
      f0_hz: number;
      stream_s: number;
      /** Newest block's entry time, so a frame without a new pulse can be stamped too. */
      blockEnteredAt_s: number;
      recording: boolean;
    }
  | {
      type: 'capture-stats';
      quanta: number;
      droppedQuanta: number;
      /** Of those: overwritten in the worklet's ring (the worker fell behind), and never delivered by the audio thread. */
      overwrittenQuanta: number;
      skippedQuanta: number;
      blocksSent: number;
      /** Quanta waiting in the worklet's ring now, the most so far, and what the ring holds. */
      backlogQuanta: number;
      maxBacklogQuanta: number;
      ringQuanta: number;
      rowsOverflowed: number;
      /** Wall time the worker spent on the stream's blocks so far (ms): its load, beside the stream's duration. */
      workerBusy_ms: number;
    }
  /** A recording ended: its samples, and its analysis as a take when it was recorded for a sound. */
  | {
      type: 'recorded';
      id: number;
      samples: Float32Array;
      sampleRateHz: number;
      ended: 'time' | 'silence' | 'stopped';
      take: TakeSummary | null;
    }
  | { type: 'take'; id: number; take: TakeSummary }
  | {
      type: 'trained';
      id: number;
      modelJson: string;
      report: TrainReportJson;
      reportText: string;
      build_ms: number;
      /** How long the worker's start-up warm-up took (NaN while it has not run). */
      warmUp_ms: number;
    }
  | { type: 'validated'; id: number; ok: true; name: string; json: string }
  | { type: 'validated'; id: number; ok: false; message: string }
  | { type: 'model-view'; id: number; view: ModelViewColumns }
  | { type: 'edited'; id: number; modelJson: string };

/** The buffers (and port) a message transfers; the caller passes them to postMessage. */
export function voiceTransferables(message: ToVoiceWorker | FromVoiceWorker): object[] {
  switch (message.type) {
    case 'open-stream':
      return [message.port];
    case 'add-take':
      return [message.samples.buffer as ArrayBuffer];
    case 'recorded':
      return [message.samples.buffer as ArrayBuffer, ...(message.take ? takeBuffers(message.take) : [])];
    case 'take':
      return takeBuffers(message.take);
    case 'live':
      return [message.rows.buffer, message.takeRows.buffer, message.enteredAt_s.buffer] as ArrayBuffer[];
    default:
      return [];
  }
}

function takeBuffers(t: TakeSummary): ArrayBuffer[] {
  return [t.t_s, t.period_s, t.mean_khz, t.variance_khz2].map((a) => a.buffer as ArrayBuffer);
}

