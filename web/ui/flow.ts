// The page's flow around a file: drop zone, loading through the lipsurf library (with
// progress and Cancel), WebAudio playback, the mouth canvas and the readout in sync with
// the audio clock, the timeline settings and the exports. main.ts wires it to the views.

import { UserFacingError, type OpenedAudio } from './decode.ts';
import {
  frameIndexAt,
  frameParamsInto,
  MouthCanvas,
  paramsAt,
  TEXT_EXPORTS,
  type AnalysisColumns,
  type Lipsurf,
  type Loaded,
  type ModelJson,
  type MouthParams,
  type PcmAudio,
  type TextExportFormat,
  type Timeline,
  type TimelineSettingsPatch,
} from './lipsurf.ts';
import { Player, outputContextTime, type PlaybackAnchor } from './player.ts';
import { readInSlicesByWorker } from './wav-pcm.ts';
import { ReadoutCanvas } from './views/readout.ts';
import { listModels, onModelsChanged, type StoredModel } from './model-store.ts';

export interface FlowOptions {
  /** The page's engine (made at page load, so its worker and WASM are ready before a drop). */
  engine: Lipsurf;
  /** A file was dropped on the page. */
  onFile: (file: File) => void;
  /** The playback time changed (every animation frame while playing). */
  onTime: (t_s: number) => void;
  /** A new timeline is shown (a new file, model or settings). */
  onTimeline: (timeline: Timeline) => void;
  /** Something failed; the message is for the page. */
  onError: (message: string) => void;
  /**
   * Another model is in use (null: the built-in one); `analysis` is set when the file was
   * analysed again for it (a model with other analysis settings).
   */
  onModel?: (modelJson: ModelJson, analysis: AnalysisColumns | null) => void;
}

export interface Flow {
  /** Analyses and animates an opened file (decoding for playback runs alongside). */
  load(fileName: string, input: OpenedAudio, onProgress: (fraction: number) => void): Promise<LoadOutcome>;
  seek(t_s: number): void;
  /** The model document in use (null: the built-in model). */
  modelJson(): ModelJson;
  /** Read by the tests' hook. */
  readonly debug: FlowDebug;
}

/** What a load found, with where its time went. */
export interface LoadOutcome extends Loaded {
  /** Drop or pick to the browser's decoding done (it runs beside the worker's work). */
  decodeMs: number;
  /** Request to answer of the worker, minus the worker's own read, analysis and timeline time. */
  transferMs: number;
}

/** Per-frame figures of the playback loop, in preallocated rings (read by the bench). */
export interface FrameStats {
  /** Script time of each animation frame's tick (mouth, readout, views), ms. */
  workMs: Float64Array;
  /** Tick start to the first task after the frame's rendering (style, layout, paint included), ms. */
  frameMs: Float64Array;
  /**
   * Audio reaching the speakers at the next animation frame (when the picture drawn in this
   * one is on screen) minus the media time the picture was drawn for, seconds.
   */
  offsetS: Float64Array;
  /** Frame index of the audio at the next animation frame minus the frame drawn. */
  frameLag: Int32Array;
  count: number;
}

export interface FlowDebug {
  timeline(): Timeline | null;
  anchor(): PlaybackAnchor | null;
  context(): AudioContext | null;
  /** AudioContext time at the speakers now (the clock the mouth follows). */
  outputTime(): number | null;
  time_s(): number;
  modelName(): string | null;
  /** How late the last video recording was stopped after the end of its sound, seconds. */
  videoStopLate_s(): number | null;
  /** How the last video was made: 'webcodecs' or 'media-recorder'. */
  videoEncoder(): string | null;
  /** Starts recording per-frame figures into rings of `capacity` frames (replacing any earlier). */
  startFrameStats(capacity: number): void;
  frameStats(): FrameStats | null;
}

/** A one-channel AudioBuffer holding `pcm` (copied into the buffer's storage), or null for a rate it refuses. */
function bufferOf(pcm: PcmAudio): AudioBuffer | null {
  try {
    const length = Math.max(1, pcm.samples.length);
    const buffer = new AudioBuffer({ numberOfChannels: 1, length, sampleRate: pcm.sampleRateHz });
    buffer.copyToChannel(pcm.samples as Float32Array<ArrayBuffer>, 0);
    return buffer;
  } catch {
    return null;
  }
}

/** The most the picture runs ahead of the audio clock to meet the audio at the screen (a 50 Hz display's frame). */
const MAX_LEAD_MS = 20;

function element<T extends HTMLElement>(id: string, type: new () => T): T {
  const el = document.getElementById(id);
  if (!(el instanceof type)) throw new Error(`index.html lacks #${id}`);
  return el;
}

const messageOf = (e: unknown) => (e instanceof Error ? e.message : String(e));

/** What is loaded now. */
interface Current {
  fileName: string;
  audio: AudioBuffer | null;
  timeline: Timeline;
  modelName: string;
}

export function mountFlow(options: FlowOptions): Flow {
  const el = {
    dropZone: element('drop-zone', HTMLElement),
    cancel: element('cancel', HTMLButtonElement),
    section: element('flow', HTMLElement),
    mouth: element('mouth', HTMLCanvasElement),
    play: element('play', HTMLButtonElement),
    pause: element('pause', HTMLButtonElement),
    rate: element('rate', HTMLSelectElement),
    readout: element('readout', HTMLOutputElement),
    readoutView: element('readout-view', HTMLCanvasElement),
    model: element('model', HTMLSelectElement),
    modelFile: element('model-file', HTMLInputElement),
    fps: element('fps', HTMLSelectElement),
    smoothing: element('smoothing', HTMLInputElement),
    shortSilence: element('short-silence', HTMLInputElement),
    minSpeech: element('min-speech', HTMLInputElement),
    closures: element('closures', HTMLInputElement),
    exportFormat: element('export-format', HTMLSelectElement),
    exportButton: element('export', HTMLButtonElement),
    videoSize: element('video-size', HTMLSelectElement),
    exportStatus: element('export-status', HTMLElement),
  };
  const engine = options.engine;
  // Start-up work of the page's own (the renderer's instance and its lazy compile, the saved
  // models' IndexedDB read) waits until the analysis worker is ready, or has failed to start:
  // the worker's start needs the main thread (it delivers the compiled module), and that
  // start is the page's path to interactive.
  const workerStarted = engine.whenReady().catch(() => undefined);
  const mouth = workerStarted.then(() => MouthCanvas.create(el.mouth, 256));
  const player = new Player();
  let current: Current | null = null;
  let mouthCanvas: MouthCanvas | null = null;
  /** The model documents picked from files, by option value; absent: the built-in one. */
  const models = new Map<string, string>();
  let lastFrame = -1;
  let lastReadout = '';
  /** What the readout shows on screen: its text on a canvas (views/readout.ts says why). */
  const readoutView = new ReadoutCanvas(el.readoutView, el.readout);
  /** The model the last timeline was built with. */
  let shownModel: ModelJson = null;
  let videoStopLate_s: number | null = null;
  let videoEncoder: string | null = null;
  /** The pose of the frame on screen, rewritten in place every frame (no allocation). */
  const pose: MouthParams = { jaw: 0, flare: 0, edges: 0, corners: 0 };
  let stats: FrameStats | null = null;
  /** The display's frame interval, a running mean of the animation frames' spacing. */
  let displayInterval_ms = 1000 / 60;
  let lastFrameTime = 0;
  /** The last tick's start and drawn media time, for the offset of its picture. */
  let statsPrev = { t_s: NaN, k: -1, startMs: 0, playing: false };
  const afterRender = new MessageChannel();
  afterRender.port1.onmessage = () => {
    if (stats && stats.count > 0) {
      const i = (stats.count - 1) % stats.frameMs.length;
      stats.frameMs[i] = performance.now() - statsPrev.startMs;
    }
  };

  mouth.then(
    (m) => {
      mouthCanvas = m;
      m.draw({ jaw: 0, flare: 0, edges: 0, corners: 0 });
    },
    (e: unknown) => options.onError(`the mouth renderer did not load: ${messageOf(e)}`),
  );

  function modelJson(): ModelJson {
    return models.get(el.model.value) ?? null;
  }

  function numberOf(input: HTMLInputElement, scale = 1): number | undefined {
    const v = input.valueAsNumber;
    return Number.isFinite(v) ? v * scale : undefined;
  }

  function settings(): TimelineSettingsPatch {
    const s: TimelineSettingsPatch = { fps: Number(el.fps.value), detect_closures: el.closures.checked };
    const smoothing = numberOf(el.smoothing, 1 / 1000);
    const short = numberOf(el.shortSilence);
    const minSpeech = numberOf(el.minSpeech);
    if (smoothing !== undefined) s.smoothing_s = smoothing;
    if (short !== undefined) s.short_silence_s = short;
    if (minSpeech !== undefined) s.min_speech_s = minSpeech;
    return s;
  }

  function setControls(): void {
    const loaded = current !== null;
    el.section.hidden = !loaded;
    el.play.disabled = !loaded || !current?.audio || player.playing;
    el.pause.disabled = !player.playing;
    el.exportButton.disabled = !loaded;
  }
  player.onStateChange = () => {
    setControls();
    lastFrame = -1;
  };

  function show(timeline: Timeline): void {
    lastFrame = -1;
    options.onTimeline(timeline);
  }

  // ---- every animation frame: the mouth and readout for the audio at the speakers now ----
  function tick(frameTime: number): void {
    requestAnimationFrame(tick);
    const dt = frameTime - lastFrameTime;
    lastFrameTime = frameTime;
    if (dt > 0 && dt < 100) displayInterval_ms += 0.1 * (dt - displayInterval_ms);
    if (!current) return;
    const computedAt = performance.now();
    // The picture made now is on screen about one display frame later: it shows the audio of then.
    const t = player.time_s(Math.min(displayInterval_ms, MAX_LEAD_MS) / 1000);
    const timeline = current.timeline;
    const k = frameIndexAt(timeline, t);
    if (stats) recordFrame(stats, computedAt, timeline);
    frameParamsInto(timeline, k, pose);
    if (k !== lastFrame && mouthCanvas) {
      mouthCanvas.draw(pose);
      lastFrame = k;
    }
    const text =
      `${t.toFixed(3)} s · jaw ${pose.jaw.toFixed(3)} · flare ${pose.flare.toFixed(3)} · ` +
      `edges ${pose.edges.toFixed(3)} · corners ${pose.corners.toFixed(3)}`;
    if (text !== lastReadout) {
      readoutView.show(text);
      el.readout.dataset['frame'] = String(k);
      el.readout.dataset['timeS'] = String(t);
      // When the time was read: lets a check compare it with the audio clock at that instant.
      el.readout.dataset['computedAtMs'] = String(computedAt);
      lastReadout = text;
      options.onTime(t);
    }
    if (stats) {
      const i = (stats.count - 1) % stats.workMs.length;
      stats.workMs[i] = performance.now() - computedAt;
      statsPrev.t_s = t;
      statsPrev.k = k;
      statsPrev.playing = player.playing;
      afterRender.port2.postMessage(null);
    }
  }

  /** Opens this frame's record; closes the previous one's offset with the audio clock now. */
  function recordFrame(s: FrameStats, startMs: number, timeline: Timeline): void {
    if (s.count > 0 && statsPrev.playing && player.playing) {
      // The audio at the speakers now, when the previous frame's picture is on screen.
      const heard_s = player.time_s();
      const j = (s.count - 1) % s.offsetS.length;
      s.offsetS[j] = heard_s - statsPrev.t_s;
      s.frameLag[j] = frameIndexAt(timeline, heard_s) - statsPrev.k;
    }
    const i = s.count % s.workMs.length;
    s.offsetS[i] = NaN;
    s.frameLag[i] = 0;
    s.frameMs[i] = NaN;
    s.count += 1;
    statsPrev.startMs = startMs;
  }
  requestAnimationFrame(tick);

  // ---- re-animation when the model or a setting changes ----
  let animating: Promise<void> | null = null;
  let again = false;
  async function reanimate(): Promise<void> {
    if (!current) return;
    if (animating) {
      again = true;
      return;
    }
    const run = async () => {
      do {
        again = false;
        const e = engine;
        const model = modelJson();
        const result = await e.animate({ model, settings: settings() });
        if (current) {
          current = { ...current, timeline: result.timeline, modelName: result.modelName };
          show(result.timeline);
          if (model !== shownModel || result.analysis) {
            shownModel = model;
            options.onModel?.(model, result.analysis);
          }
        }
      } while (again);
    };
    animating = run()
      .catch((err: unknown) => options.onError(`The settings could not be applied: ${messageOf(err)}`))
      .finally(() => {
        animating = null;
      });
    await animating;
  }
  for (const input of [el.fps, el.closures, el.model]) input.addEventListener('input', () => void reanimate());
  for (const input of [el.smoothing, el.shortSilence, el.minSpeech]) {
    input.addEventListener('change', () => void reanimate());
  }

  // ---- trained models saved by the Train page (IndexedDB), after "Built-in model" ----
  const SAVED = 'saved:';
  async function refreshSavedModels(): Promise<void> {
    let listed: StoredModel[];
    try {
      listed = (await listModels()).models;
    } catch {
      return; // no IndexedDB (a private window may refuse it): only the built-in model and files
    }
    const selected = el.model.value;
    for (const o of [...el.model.options]) if (o.value.startsWith(SAVED)) o.remove();
    for (const key of [...models.keys()]) if (key.startsWith(SAVED)) models.delete(key);
    listed.forEach((m, i) => {
      const value = `${SAVED}${m.id}`;
      models.set(value, m.json);
      // new Option(text): the name is text, never markup.
      el.model.add(new Option(`Trained: ${m.name}`, value), 1 + i);
    });
    const still = [...el.model.options].some((o) => o.value === selected);
    el.model.value = still ? selected : 'builtin';
    if (!still) void reanimate();
  }
  void workerStarted.then(refreshSavedModels);
  onModelsChanged(() => void refreshSavedModels());

  el.modelFile.addEventListener('change', async () => {
    const file = el.modelFile.files?.[0];
    if (!file) return;
    const text = await file.text();
    const previous = el.model.value;
    const value = `file:${file.name}`;
    models.set(value, text);
    let option = [...el.model.options].find((o) => o.value === value);
    if (!option) {
      option = new Option(`Model file: ${file.name}`, value);
      el.model.add(option);
    }
    el.model.value = value;
    if (!current) return;
    try {
      const e = engine;
      const result = await e.animate({ model: text, settings: settings() });
      current = { ...current, timeline: result.timeline, modelName: result.modelName };
      show(result.timeline);
      shownModel = text;
      options.onModel?.(text, result.analysis);
    } catch (err) {
      models.delete(value);
      option.remove();
      el.model.value = previous;
      options.onError(`The model file “${file.name}” could not be used: ${messageOf(err)}`);
    }
  });

  // ---- transport ----
  el.play.addEventListener('click', () => void player.play());
  el.pause.addEventListener('click', () => player.pause());
  el.rate.addEventListener('input', () => player.setRate(Number(el.rate.value)));
  document.addEventListener('keydown', (e) => {
    const target = e.target as HTMLElement | null;
    if (e.key !== ' ' || !current || target?.closest('input, select, button, textarea, canvas')) return;
    e.preventDefault();
    if (player.playing) player.pause();
    else void player.play();
  });

  el.cancel.addEventListener('click', () => {
    engine.cancel();
  });

  // ---- drop anywhere ----
  let dragDepth = 0;
  const hasFiles = (e: DragEvent) => [...(e.dataTransfer?.types ?? [])].includes('Files');
  const setDragging = (on: boolean) => {
    el.dropZone.hidden = !on;
    document.body.classList.toggle('dragging', on);
  };
  document.addEventListener('dragenter', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    dragDepth += 1;
    setDragging(true);
  });
  document.addEventListener('dragover', (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy';
    setDragging(true);
  });
  document.addEventListener('dragleave', () => {
    dragDepth = Math.max(0, dragDepth - 1);
    if (dragDepth === 0) setDragging(false);
  });
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    dragDepth = 0;
    setDragging(false);
    const file = e.dataTransfer?.files[0];
    if (!file) return;
    performance.mark('lipsurf:drop');
    options.onFile(file);
  });

  // ---- exports ----
  async function exportCurrent(format: string): Promise<void> {
    if (!current) return;
    // The export helpers are fetched on the first export (not first load).
    const { download, recordVideo, sheetFramePx, stemOf } = await import('./exports.ts');
    if (!current) return;
    const e = engine;
    const stem = stemOf(current.fileName);
    if ((TEXT_EXPORTS as readonly string[]).includes(format)) {
      const out = await e.exportText(format as TextExportFormat, current.fileName);
      download(new Blob([out.text], { type: out.mime }), `${stem}.${out.extension}`);
    } else if (format === 'png') {
      const px = sheetFramePx(current.timeline.t_s.length);
      if (px === 0) throw new Error('the file has too many frames for one sprite sheet');
      const sheet = await e.spriteSheet(px, `${stem}.sheet.png`);
      download(new Blob([sheet.png], { type: 'image/png' }), `${stem}.sheet.png`);
      download(new Blob([sheet.indexJson], { type: 'application/json' }), `${stem}.sheet.json`);
    } else if (format === 'webm') {
      if (!current.audio) throw new Error('the browser could not decode this file for playback');
      const size = Number(el.videoSize.value);
      const progress = (f: number) => {
        el.exportStatus.textContent = `Encoding the video… ${Math.round(f * 100)} %`;
      };
      // WebCodecs where the browser has VP8/VP9 and Opus encoders (faster than real time, exact
      // length); else MediaRecorder, which records in real time.
      // The encoder and the WebM muxer are fetched on the first video export (not first load).
      const { canEncodeVideo, encodeVideo } = await import('./video.ts');
      if (await canEncodeVideo(size, current.timeline.fps, current.audio.numberOfChannels)) {
        const blob = await encodeVideo(current.audio, current.timeline, size, progress);
        videoEncoder = 'webcodecs';
        videoStopLate_s = 0;
        download(blob, `${stem}.webm`);
        return;
      }
      videoEncoder = 'media-recorder';
      const blob = await recordVideo(
        current.audio,
        current.timeline,
        size,
        (f) => {
          el.exportStatus.textContent = `Recording the video… ${Math.round(f * 100)} %`;
        },
        (late_s) => {
          videoStopLate_s = late_s;
        },
      );
      download(blob, `${stem}.webm`);
    } else {
      throw new Error(`unknown export ${format}`);
    }
  }
  el.exportButton.addEventListener('click', () => {
    const format = el.exportFormat.value;
    const label = el.exportFormat.selectedOptions[0]?.textContent ?? format;
    el.exportButton.disabled = true;
    el.exportStatus.textContent = `Exporting ${label}…`;
    exportCurrent(format).then(
      () => {
        el.exportStatus.textContent = `Exported ${label}.`;
      },
      (err: unknown) => {
        el.exportStatus.textContent = '';
        options.onError(`The export failed: ${messageOf(err)}`);
      },
    ).finally(() => {
      el.exportButton.disabled = current === null;
    });
  });

  setControls();

  return {
    async load(fileName, input, onProgress) {
      el.cancel.hidden = false;
      const started = performance.now();
      let loaded: Loaded;
      let audio: AudioBuffer | null;
      let decodeMs = 0;
      let transferMs = 0;
      try {
        const decode = () =>
          input.decode().then((a) => {
            decodeMs = performance.now() - started;
            return a;
          });
        // A mono WAV plays the core's samples of it, but for a long one (which the worker reads
        // in slices and keeps no samples of); that and anything else is decoded beside the analysis.
        const decoded = !input.monoWav
          ? decode()
          : input.wav instanceof Blob
            ? readInSlicesByWorker(input.wav).then((long) => (long ? decode() : null))
            : null;
        const requested = performance.now();
        const answer = engine
          .load(
            { wav: input.wav, pcm: input.pcm },
            { model: modelJson(), settings: settings(), onProgress, returnSamples: input.monoWav },
          )
          .then((l) => ({ l, roundTripMs: performance.now() - requested }));
        const [a, { l, roundTripMs }] = await Promise.all([decoded, answer]);
        loaded = l;
        audio = (l.samples && bufferOf(l.samples)) ?? a ?? (await decode());
        transferMs = Math.max(0, roundTripMs - l.readMs - l.analysisMs - l.timelineMs);
      } catch (err) {
        if (messageOf(err) === 'analysis cancelled') {
          throw new UserFacingError(`The analysis of “${fileName}” was cancelled.`);
        }
        throw err;
      } finally {
        el.cancel.hidden = true;
      }
      player.setBuffer(audio);
      shownModel = modelJson();
      current = { fileName, audio, timeline: loaded.timeline, modelName: loaded.modelName };
      setControls();
      show(loaded.timeline);
      mouthCanvas?.draw(paramsAt(loaded.timeline, 0));
      lastFrame = 0;
      // Drop-to-animation-ready ends here: the timeline is shown and the mouth drawn for it.
      performance.mark('lipsurf:animation-ready');
      // And the first paint: the task after the next frame's rendering has run.
      requestAnimationFrame(() => {
        const paint = new MessageChannel();
        paint.port1.onmessage = () => performance.mark('lipsurf:first-paint');
        paint.port2.postMessage(null);
      });
      return { ...loaded, decodeMs, transferMs };
    },
    seek(t_s) {
      player.seek(t_s);
      lastFrame = -1;
    },
    modelJson,
    debug: {
      timeline: () => current?.timeline ?? null,
      anchor: () => player.currentAnchor(),
      context: () => (current ? player.context() : null),
      outputTime: () => (current ? outputContextTime(player.context()) : null),
      time_s: () => player.time_s(),
      modelName: () => current?.modelName ?? null,
      videoStopLate_s: () => videoStopLate_s,
      videoEncoder: () => videoEncoder,
      startFrameStats(capacity) {
        stats = {
          workMs: new Float64Array(capacity),
          frameMs: new Float64Array(capacity),
          offsetS: new Float64Array(capacity),
          frameLag: new Int32Array(capacity),
          count: 0,
        };
      },
      frameStats: () => stats,
    },
  };
}
