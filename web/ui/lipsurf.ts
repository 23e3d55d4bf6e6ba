// lipsurf as a library for web apps: analyse a voice into a mouth timeline in a worker, and
// draw the mouth on a canvas with the core renderer. The lipsurf page uses only this module.
//
//   import { analyze, MouthCanvas, paramsAt } from './web/ui/lipsurf.ts';
//   const timeline = await analyze(audioBuffer, { fps: 24 });
//   const mouth = await MouthCanvas.create(canvas);
//   mouth.draw(paramsAt(timeline, 1.5));
//
// `Lipsurf` is the long-lived engine behind `analyze`: one worker (spawned when the engine is
// made, so its WASM loads while the user picks a file) that keeps the loaded file's analysis,
// so `animate()` with another model or other settings re-runs only what changed.

// The first-load build of the facade (the worker loads the full one when it first needs it).
import type * as Lite from '../pkg/lipsurf_wasm_lite.js';
import type { MouthRenderer } from '../pkg/lipsurf_wasm_lite.js';
import { mixToMono } from '../shared/audio.ts';
import {
  assertNever,
  REPLY_TYPE,
  transferablesOf,
  type AnalysedReply,
  type Animated,
  type AnalysisColumns,
  type FromWorker,
  type InitMessage,
  type ModelJson,
  type ModelViewReply,
  type MouthParams,
  type PcmAudio,
  type Replies,
  type TextExportFormat,
  type TimelineColumns,
  type TimelineSettingsPatch,
  type ToWorker,
  type WaveformPeaks,
} from '../shared/protocol.ts';

export { frameIndexAt, frameParamsInto, paramsAt, PEAK_BLOCK_SAMPLES, TEXT_EXPORTS } from '../shared/protocol.ts';
export type {
  AnalysisColumns,
  ModelJson,
  ModelViewColumns,
  MouthParams,
  PcmAudio,
  PulseValues,
  SampleSource,
  SurfaceTrack,
  TextExportFormat,
  TimelineColumns as Timeline,
  TimelineSettingsPatch,
  WaveformPeaks,
} from '../shared/protocol.ts';

export interface AnimateOptions {
  /** A lipsurf-model document (JSON text); absent or null for the built-in model. */
  model?: ModelJson;
  /** Frames per second, 12–120 (default 30). */
  fps?: number;
  /** Further timeline settings; `fps` above wins over `settings.fps`. */
  settings?: TimelineSettingsPatch;
}

export interface LoadOptions extends AnimateOptions {
  onProgress?: (fraction: number) => void;
  /**
   * Send back the core's mono samples of a WAV file (`Loaded.samples`): a mono file's playback
   * audio. A long file (over `STREAM_MIN_S`) is read by the worker in slices and never comes back.
   */
  returnSamples?: boolean;
}

/** Decoded mono samples, or a function that makes them when they are needed. */
export type PcmSource = PcmAudio | (() => Promise<PcmAudio | null>);

/**
 * Input of `Lipsurf.load`. A WAV file is best given as the File (Blob) itself: it goes to the
 * worker without a copy and is read there by the core's WAV reader (the CLI's samples). `pcm`
 * is used when there is no WAV or the core cannot read it; as a function it is only called then.
 */
export interface AudioInput {
  wav: Blob | ArrayBuffer | null;
  pcm: PcmSource | null;
}

/** The answer of a load: the analysis of the file and its animation. */
export interface Loaded extends Omit<Animated, 'analysis'> {
  analysis: AnalysisColumns;
}

export type Analysed = Omit<AnalysedReply, 'type' | 'id'>;

interface Pending {
  expect: FromWorker['type'];
  resolve: (m: FromWorker) => void;
  reject: (e: Error) => void;
  onProgress: ((fraction: number) => void) | undefined;
}

/** An error of the worker for one request; `needsPcm` when the core refused WAV bytes that came alone. */
class WorkerError extends Error {
  constructor(
    message: string,
    readonly needsPcm: boolean,
  ) {
    super(message);
  }
}

function settingsOf(options: AnimateOptions): TimelineSettingsPatch {
  const s: TimelineSettingsPatch = { ...options.settings };
  if (options.fps !== undefined) s.fps = options.fps;
  return s;
}

/** Distributes Omit over a union, so each request keeps its own fields. */
type Without<T, K extends PropertyKey> = T extends unknown ? Omit<T, K> : never;

/** The analysis engine: one worker holding the loaded file. */
export class Lipsurf {
  private worker!: Worker;
  private ready!: Promise<void>;
  private nextId = 1;
  private readonly pending = new Map<number, Pending>();
  /** The last input that loaded (kept without copies), to restore the worker's state after a cancel. */
  private lastGood: { wav: Blob | null; pcm: PcmSource | null; model: ModelJson; settings: TimelineSettingsPatch } | null =
    null;
  private stale = false;

  /** Starts the worker at once; `whenReady()` says when its WASM module is loaded. */
  constructor() {
    this.spawn();
  }

  /** Starts the worker and waits until its WASM module is loaded. */
  static async create(): Promise<Lipsurf> {
    const engine = new Lipsurf();
    await engine.whenReady();
    return engine;
  }

  whenReady(): Promise<void> {
    return this.ready;
  }

  /**
   * Analyses `input` and builds its timeline. ArrayBuffers in `input` are transferred (a
   * Blob is not copied at all). On failure the previously loaded file stays loaded.
   */
  async load(input: AudioInput, options: LoadOptions = {}): Promise<Loaded> {
    const model = options.model ?? null;
    const settings = settingsOf(options);
    const wav = input.wav instanceof ArrayBuffer ? new Blob([input.wav]) : input.wav;
    const returnSamples = options.returnSamples ?? false;
    const pcmNow = input.pcm && typeof input.pcm !== 'function' ? input.pcm : null;
    // What restores the worker after a cancel: the Blob and the producer as they are; a
    // PcmAudio value is transferred, so that one case keeps a copy.
    const keepPcm = pcmNow ? { samples: pcmNow.samples.slice(), sampleRateHz: pcmNow.sampleRateHz } : input.pcm;
    const base = { type: 'load', model, settings, returnSamples } as const;
    let answer;
    try {
      // A WAV goes alone first: the decoded samples are only made if the core cannot read it.
      answer = await this.request({ ...base, wav, pcm: wav ? null : await resolvePcm(input.pcm) }, options.onProgress);
    } catch (e) {
      if (!(e instanceof WorkerError && e.needsPcm) || !input.pcm) throw e;
      const pcm = pcmNow ?? (await resolvePcm(input.pcm));
      if (!pcm) throw new Error(e.message);
      answer = await this.request({ ...base, wav: null, pcm, wavReaderError: e.message }, options.onProgress);
    }
    if (answer.analysis === null) throw new Error('the worker sent no analysis for a new file');
    this.lastGood = { wav, pcm: keepPcm, model, settings };
    this.stale = false;
    return { ...answer, analysis: answer.analysis };
  }

  /** Rebuilds the loaded file's timeline with another model or other settings. */
  async animate(options: AnimateOptions = {}): Promise<Animated> {
    await this.restoreIfStale();
    const model = options.model ?? null;
    const settings = settingsOf(options);
    const answer = await this.request({ type: 'animate', model, settings });
    if (this.lastGood) this.lastGood = { ...this.lastGood, model, settings };
    return answer;
  }

  /**
   * Analyses audio with the core's default analysis settings, leaving the loaded file alone
   * (the CLI's `analyze`). Buffers are transferred.
   */
  async analyzeOnly(input: { wav: Blob | ArrayBuffer | null; pcm: PcmAudio | null }): Promise<Analysed> {
    const { type: _t, id: _i, ...rest } = await this.request({ type: 'analyze', wav: input.wav, pcm: input.pcm });
    return rest;
  }

  /** What the views draw of a model (null: built-in), with the loaded file's pulses placed on it when asked. */
  async modelView(modelJson: ModelJson, grid: { gridNx: number; gridNy: number }, trackOfLoaded: boolean): Promise<ModelViewReply> {
    if (trackOfLoaded) await this.restoreIfStale();
    return this.request({ type: 'model-view', modelJson, ...grid, trackOfLoaded });
  }

  /** The loaded file's waveform envelope, min and max per block of `blockSamples`. */
  async peaks(blockSamples: number): Promise<WaveformPeaks> {
    await this.restoreIfStale();
    return (await this.request({ type: 'peaks', blockSamples })).peaks;
  }

  /** The current timeline in one of the text formats. */
  async exportText(format: TextExportFormat, soundFile: string): Promise<{ text: string; mime: string; extension: string }> {
    await this.restoreIfStale();
    return this.request({ type: 'export', format, soundFile });
  }

  /** Every frame of the current timeline in one PNG grid, and its JSON index. */
  async spriteSheet(framePx: number, image: string): Promise<{ png: ArrayBuffer; indexJson: string }> {
    await this.restoreIfStale();
    return this.request({ type: 'sprite-sheet', framePx, image });
  }

  /** Stops a running analysis (its promise rejects with "analysis cancelled"). */
  cancel(): void {
    this.worker.terminate();
    this.failAll(new Error('analysis cancelled'));
    this.spawn();
    this.stale = this.lastGood !== null;
  }

  private async restoreIfStale(): Promise<void> {
    if (!this.stale || !this.lastGood) return;
    const { wav, pcm, model, settings } = this.lastGood;
    this.stale = false;
    await this.load({ wav, pcm }, { model, settings });
  }

  private request<M extends Without<ToWorker, 'id'>>(
    message: M,
    onProgress?: (fraction: number) => void,
  ): Promise<Replies[M['type']]> {
    const id = this.nextId++;
    const sent = { ...message, id } as ToWorker;
    return new Promise((resolve, reject) => {
      const expect = REPLY_TYPE[sent.type];
      this.pending.set(id, { expect, resolve: resolve as (m: FromWorker) => void, reject, onProgress });
      this.worker.postMessage(sent, transferablesOf(sent));
    });
  }

  private spawn(): void {
    const worker = new Worker(new URL('../worker/lipsurf.worker.ts', import.meta.url), {
      type: 'module',
      name: 'lipsurf',
    });
    this.worker = worker;
    // The worker instantiates the module this realm compiled (one fetch, one compile per page).
    compiledModule().then(
      (module) => worker.postMessage({ type: 'init', module } satisfies InitMessage),
      () => worker.postMessage({ type: 'init', module: null } satisfies InitMessage),
    );
    this.ready = new Promise<void>((resolve, reject) => {
      worker.onmessage = (event: MessageEvent<FromWorker>) => this.handle(event.data, resolve, reject);
      worker.onerror = (event: ErrorEvent) => {
        const error = new Error(`the lipsurf worker failed: ${event.message || 'it could not start'}`);
        reject(error);
        this.failAll(error);
      };
    });
    this.ready.catch(() => undefined); // observed through whenReady() and the requests
  }

  private failAll(reason: Error): void {
    for (const p of this.pending.values()) p.reject(reason);
    this.pending.clear();
  }

  private settle(id: number, message: FromWorker): void {
    const p = this.pending.get(id);
    if (!p) return;
    this.pending.delete(id);
    if (message.type === p.expect) p.resolve(message);
    else p.reject(new Error(`the worker answered ${p.expect} with ${message.type}`));
  }

  private handle(message: FromWorker, ready: () => void, notReady: (e: Error) => void): void {
    switch (message.type) {
      case 'ready':
        ready();
        break;
      case 'progress':
        this.pending.get(message.id)?.onProgress?.(message.fraction);
        break;
      case 'animated':
      case 'analysed':
      case 'model-view':
      case 'peaks':
      case 'exported':
      case 'sprite-sheet':
        this.settle(message.id, message);
        break;
      case 'error': {
        const error = new WorkerError(message.message, message.needsPcm);
        if (message.id === null) {
          notReady(error);
          this.failAll(error);
          break;
        }
        const p = this.pending.get(message.id);
        this.pending.delete(message.id);
        p?.reject(error);
        if (message.fatal) {
          this.worker.terminate();
          this.failAll(new Error('the analysis module crashed and was restarted'));
          this.spawn();
          this.stale = this.lastGood !== null;
        }
        break;
      }
      default:
        assertNever(message);
    }
  }
}

async function resolvePcm(pcm: PcmSource | null): Promise<PcmAudio | null> {
  if (pcm === null) return null;
  return typeof pcm === 'function' ? pcm() : pcm;
}

let shared: Lipsurf | null = null;

/** The page's one engine (made on first use). */
export function sharedEngine(): Lipsurf {
  shared ??= new Lipsurf();
  return shared;
}

/** Mono samples of an AudioBuffer (channels averaged, as the core's WAV reader mixes). */
export function monoOf(audio: AudioBuffer): PcmAudio {
  const channels = Array.from({ length: audio.numberOfChannels }, (_, c) => audio.getChannelData(c));
  return { samples: mixToMono(channels), sampleRateHz: audio.sampleRate };
}

/** Analyses a decoded voice and returns its mouth timeline (one shared engine per page). */
export async function analyze(audio: AudioBuffer, options: AnimateOptions = {}): Promise<TimelineColumns> {
  const loaded = await sharedEngine().load({ wav: null, pcm: async () => monoOf(audio) }, options);
  return loaded.timeline;
}

let compiled: Promise<WebAssembly.Module> | null = null;

/** The facade's WASM module, fetched and compiled once per page (streaming where the server allows). */
export function compiledModule(): Promise<WebAssembly.Module> {
  compiled ??= (async () => {
    const url = new URL('../pkg/lipsurf_wasm_lite_bg.wasm', import.meta.url);
    const response = await fetch(url);
    if (!response.ok) throw new Error(`the analysis module could not be fetched (${response.status})`);
    try {
      return await WebAssembly.compileStreaming(response.clone());
    } catch {
      return WebAssembly.compile(await response.arrayBuffer());
    }
  })();
  return compiled;
}

type LiteGlue = typeof Lite;

/**
 * The first-load module's wasm-bindgen glue, imported by URL instead of bundled: the page (for
 * the renderer) and the analysis worker both instantiate the module, and a bundled copy in each
 * realm's bundle would be fetched twice. Vite emits the file once, as an asset (minified by a
 * plugin in vite.config.ts); the worker imports the same URL (`web/worker/lipsurf.worker.ts`).
 */
function importLiteGlue(): Promise<LiteGlue> {
  return import(/* @vite-ignore */ new URL('../pkg/lipsurf_wasm_lite.js', import.meta.url).href) as Promise<LiteGlue>;
}

let wasmReady: Promise<LiteGlue> | null = null;

/** Instantiates the renderer's WASM module in this realm (once per page; later calls share it). */
export function loadRenderer(): Promise<LiteGlue> {
  wasmReady ??= Promise.all([importLiteGlue(), compiledModule()]).then(async ([glue, module]) => {
    await glue.default({ module_or_path: module });
    return glue;
  });
  return wasmReady;
}

/** The mouth drawn by the core renderer (tiny-skia) into a square canvas of `sizePx`. */
export class MouthCanvas {
  private readonly ctx: CanvasRenderingContext2D;
  private readonly image: ImageData;

  private constructor(
    readonly canvas: HTMLCanvasElement | OffscreenCanvas,
    private readonly renderer: MouthRenderer,
  ) {
    const ctx = canvas.getContext('2d') as CanvasRenderingContext2D | null;
    if (!ctx) throw new Error('the canvas has no 2D context');
    this.ctx = ctx;
    this.image = new ImageData(renderer.size_px, renderer.size_px);
  }

  /** Loads the renderer (once per page) and sizes `canvas` to `sizePx` × `sizePx` pixels. */
  static async create(canvas: HTMLCanvasElement | OffscreenCanvas, sizePx = 256): Promise<MouthCanvas> {
    const glue = await loadRenderer();
    canvas.width = sizePx;
    canvas.height = sizePx;
    return new MouthCanvas(canvas, new glue.MouthRenderer(sizePx));
  }

  /** Draws one pose: the renderer writes into one ImageData kept for the canvas, then it is blitted (no allocation). */
  draw(p: MouthParams): void {
    this.renderer.render_into(p.jaw, p.flare, p.edges, p.corners, this.image.data);
    this.ctx.putImageData(this.image, 0, 0);
  }
}
