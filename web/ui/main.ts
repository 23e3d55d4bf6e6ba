// The page: pick or drop a file, analyse it through the lipsurf library, show the pulse count,
// the segments and the views. The previous file's results stay on screen when a new file fails.

import { SEGMENT_KINDS, segmentCounts } from '../shared/protocol.ts';
import { openAudio, UserFacingError } from './decode.ts';
import { saveModel } from './model-store.ts';
import { loadTake, saveTake } from './take-store.ts';
import { mountFlow, type LoadOutcome } from './flow.ts';
import type { LipsurfHook } from './hook.ts';
import { PEAK_BLOCK_SAMPLES, sharedEngine, type AnalysisColumns } from './lipsurf.ts';
import { PARAMS } from './views/colors.ts';
import { mountHeatMap, mountMomentPlane, mountTimeline } from './views/mount.ts';

// The worker and its WASM module start loading now, while the user picks a file; the page's
// own instance (the mouth renderer, flow.ts) follows once the worker is ready.
const engine = sharedEngine();

type PageState = 'loading' | 'idle' | 'busy' | 'done' | 'error';

function element<T extends HTMLElement>(id: string, type: new () => T): T {
  const el = document.getElementById(id);
  if (!(el instanceof type)) throw new Error(`index.html lacks #${id}`);
  return el;
}

const app = element('app', HTMLElement);
const fileInput = element('audio-file', HTMLInputElement);
const status = element('status', HTMLElement);
const progress = element('progress', HTMLProgressElement);
const errorBox = element('error', HTMLElement);
const results = element('results', HTMLElement);
const canvas = element('moment-plane', HTMLCanvasElement);
const fields = {
  file: element('result-file', HTMLElement),
  pulses: element('result-pulses', HTMLElement),
  duration: element('result-duration', HTMLElement),
  segments: element('result-segments', HTMLElement),
  speed: element('result-speed', HTMLElement),
  source: element('result-source', HTMLElement),
};

let shown: { columns: AnalysisColumns } | null = null;
// Playback, the mouth, settings and exports (flow.ts, through the lipsurf library); the views follow it.
const flow = mountFlow({
  engine,
  onFile: (file) => void analyzeFile(file),
  onTime: (t_s) => showTime(t_s),
  onTimeline: (t) => {
    const curves = { t_s: t.t_s, jaw: t.jaw, flare: t.flare, edges: t.edges, corners: t.corners };
    timeline.set({ curves, closures: t.closures });
  },
  onError: (message) => showError(message),
  onModel: (modelJson, analysis) => {
    if (analysis) shown = { columns: analysis };
    void showModelViews(shown !== null, modelJson).catch((e: unknown) =>
      showError(`the model could not be drawn: ${e instanceof Error ? e.message : e}`),
    );
  },
});

function setState(state: PageState, message: string): void {
  app.dataset['state'] = state;
  status.textContent = message;
  progress.hidden = state !== 'busy';
}

function showError(message: string): void {
  errorBox.textContent = message;
  errorBox.hidden = false;
  setState('error', shown ? 'The previous results are still shown.' : 'Pick an audio file to analyse.');
}

// The views (web/ui/views): the moment plane, the four surface heat maps and the timeline.
const plane = mountMomentPlane(canvas);
const heatMaps = PARAMS.map((p) => mountHeatMap(element(`surface-${p}`, HTMLCanvasElement), p));
const timeline = mountTimeline(element('timeline', HTMLCanvasElement), { onSeek: (t_s) => flow.seek(t_s) });

/** Shows time `t_s` in every view: the playhead, and the pulse sounding then. */
function showTime(t_s: number | null): void {
  timeline.setPlayhead(t_s);
  plane.setCurrent(t_s);
  for (const view of heatMaps) view.setCurrent(t_s);
}
/** Cells of the heat maps' grids over R (96 × 64 cells: 6144 surface evaluations, well under 1 ms). */
const VIEW_GRID = { gridNx: 96, gridNy: 64 } as const;

/**
 * Places the loaded file's pulses on a model (in the worker, which holds them) and shows model
 * and track in every view. `modelJson` is a lipsurf-model document, or null for the built-in
 * model: call this again with the new document when the model changes.
 */
async function showModelViews(withTrack: boolean, modelJson: string | null = null): Promise<void> {
  const result = await engine.modelView(modelJson, VIEW_GRID, withTrack);
  for (const view of [plane, ...heatMaps]) {
    view.setModel(result.view);
    view.setTrack(result.track);
  }
}

function showResults(fileName: string, outcome: LoadOutcome): void {
  const a = outcome.analysis;
  const counts = segmentCounts(a.segments.kind);
  fields.file.textContent = fileName;
  fields.pulses.textContent = String(a.pulses.t_s.length);
  fields.duration.textContent = `${a.duration_s.toFixed(3)} s at ${a.sample_rate_hz} Hz`;
  fields.segments.textContent = SEGMENT_KINDS.map((k) => `${counts[k]} ${k}`).join(', ');
  const realTime = a.duration_s / (outcome.analysisMs / 1000);
  fields.speed.textContent = `${outcome.analysisMs.toFixed(1)} ms (${Math.round(realTime)}× real time)`;
  fields.source.textContent =
    outcome.source === 'wav-reader'
      ? 'lipsurf WAV reader (the same samples as the CLI)'
      : `browser decoder at ${a.sample_rate_hz} Hz` +
        (outcome.wavReaderError ? ` (the lipsurf WAV reader refused it: ${outcome.wavReaderError})` : '');
  results.hidden = false;
  shown = { columns: a };
  timeline.set({ duration_s: a.duration_s, segments: a.segments, peaks: null });
  // The waveform envelope is drawn when it arrives (it is not on the drop's critical path).
  engine.peaks(PEAK_BLOCK_SAMPLES).then(
    (peaks) => timeline.set({ peaks }),
    () => undefined,
  );
  // The views of the model follow once the mouth is ready (they are not on the drop's critical path).
  void showModelViews(true, flow.modelJson()).catch((e: unknown) => showError(`the views could not be drawn: ${e instanceof Error ? e.message : e}`));
}

async function analyzeFile(file: File): Promise<void> {
  errorBox.hidden = true;
  setState('busy', `Decoding ${file.name}…`);
  progress.value = 0;
  try {
    const input = await openAudio(file);
    setState('busy', `Analysing ${file.name}…`);
    const outcome = await flow.load(file.name, input, (fraction) => {
      progress.value = fraction;
    });
    showResults(file.name, outcome);
    hook.last = { ...outcome, fileName: file.name };
    setState('done', `Analysed ${file.name}.`);
  } catch (e) {
    const reason = e instanceof Error ? e.message : String(e);
    showError(e instanceof UserFacingError ? reason : `${file.name} could not be analysed: ${reason}`);
  }
}

const hook: LipsurfHook = {
  last: null,
  analyzeWav: (bytes) => engine.analyzeOnly({ wav: bytes, pcm: null }),
  analyzePcm: (pcm) => engine.analyzeOnly({ wav: null, pcm }),
  flow: flow.debug,
  stores: { saveModel, saveTake },
};
window.__lipsurf = hook;

/**
 * `index.html#take=<id>`: the Live page's recorded take, opened as if it had been dropped.
 * The id is looked up in the take store only; it is never put into the page as markup.
 */
async function openTakeFromHash(): Promise<void> {
  const m = /^#take=([\w-]{1,64})$/.exec(location.hash);
  if (!m) return;
  let file: File | null = null;
  try {
    file = await loadTake(m[1]!);
  } catch (e) {
    showError(`The take could not be read: ${e instanceof Error ? e.message : e}`);
    return;
  }
  if (!file) {
    showError('That take is no longer stored. Record it again on the Live page.');
    return;
  }
  await analyzeFile(file);
}
void openTakeFromHash();
window.addEventListener('hashchange', () => void openTakeFromHash());

fileInput.addEventListener('change', () => {
  const file = fileInput.files?.[0];
  if (file) void analyzeFile(file);
});

setState('loading', 'Loading the analysis module…');
engine.whenReady().then(
  () => {
    setState('idle', 'Ready. Pick an audio file to analyse.');
    // Time to interactive ends here: the engine's WASM is loaded and every control works.
    performance.mark('lipsurf:interactive');
    void showModelViews(false).catch((e: unknown) => showError(`the model could not be drawn: ${e instanceof Error ? e.message : e}`));
  },
  (e: unknown) => showError(e instanceof Error ? e.message : String(e)),
);
