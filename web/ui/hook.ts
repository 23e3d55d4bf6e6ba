// The pages' test and bench hooks: `window.__lipsurf` (the Animate page's engine, installed by
// main.ts), `__lipsurfTrain` and `__lipsurfModels` (train/main.ts, train/models-ui.ts) and
// `__lipsurfLive` (live/main.ts). Types only, in one place, so the Playwright specs see them too.

import type { FlowDebug, LoadOutcome } from './flow.ts';
import type { Analysed, PcmAudio } from './lipsurf.ts';
import type { QuarantinedModel, StoredModel } from './model-store.ts';

export interface LipsurfHook {
  /** The last load shown on the page. */
  last: (LoadOutcome & { fileName: string }) | null;
  /** Analyse WAV bytes with the core's reader and default settings (the CLI's path). The buffer is transferred. */
  analyzeWav(bytes: ArrayBuffer): Promise<Analysed>;
  /** Analyse mono samples with the default settings. The samples' buffer is transferred. */
  analyzePcm(pcm: PcmAudio): Promise<Analysed>;
  /** The playback flow: the timeline shown, the audio clock and the playback anchor. */
  flow?: FlowDebug;
  /** The shared stores, as the Train and Live pages write them (tests put models and takes there). */
  stores?: {
    saveModel(name: string, json: string): Promise<{ id: string }>;
    saveTake(wav: ArrayBuffer, name: string): Promise<string>;
  };
}

/** The Train page: its takes as captured, the model built from them, and build timings. */
export interface LipsurfTrainHook {
  takeWavs(): { sound: string; source: string; wavBase64: string }[];
  modelJson(): string | null;
  buildMs(): number | null;
  /** Builds the model `n` more times from the same takes; each build's time (the model shown stays). */
  rebuildMs(n: number): Promise<number[]>;
}

/** The Train page's saved-models panel: the store as that page uses it. */
export interface LipsurfModelsHook {
  save(name: string, json: string): Promise<StoredModel>;
  list(): Promise<{ models: StoredModel[]; quarantined: QuarantinedModel[] }>;
}

/** The Live page: latency and frame timing, capture health, the mouth history. */
export interface LipsurfLiveHook {
  /** The newest latencies (sample entering the worklet → the frame drawing it), ms. */
  latencies_ms(): number[];
  /** Every latency of the session since Start, from a 0.1 ms histogram (max exact). */
  latencySummary(): { count: number; median_ms: number; p95_ms: number; max_ms: number };
  frameIntervals_ms(): number[];
  /** Capture health: quanta seen, lost (overwritten + skipped), the worklet ring's backlog now, at most, and its size; the worker's time. */
  dropped(): {
    quanta: number;
    dropped: number;
    overwritten: number;
    skipped: number;
    backlog: number;
    maxBacklog: number;
    ringQuanta: number;
    /** Wall time the voice worker spent on the stream's blocks (ms). */
    workerBusy_ms: number;
    sampleRateHz: number;
  };
  history(): { t_s: number; raw: number[]; smoothed: number[] }[];
  /** readyState of every track of the stream opened last ('ended' once stopped). */
  trackStates(): string[];
}

declare global {
  interface Window {
    __lipsurf?: LipsurfHook;
    __lipsurfTrain?: LipsurfTrainHook;
    __lipsurfModels?: LipsurfModelsHook;
    __lipsurfLive?: LipsurfLiveHook;
  }
}
