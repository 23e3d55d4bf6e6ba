// The Live page: microphone → capture worklet → voice worker (pulses, model, causal smoother)
// → mouth on every display frame, with the live track fading on the moment plane.
//
// Latency, per pulse: from the AudioContext time at which the sample completing the pulse
// entered the worklet (stamped there with the worklet's currentTime) to the AudioContext time
// of the animation frame that first draws the mouth with that pulse in it. The frame reaches
// the screen at the next display refresh, one display frame later at most (shown beside it).

import { MouthCanvas } from '../lipsurf.ts';
import { listModels, onModelsChanged, type StoredModel } from '../model-store.ts';
import { saveTake } from '../take-store.ts';
import { MIC_MESSAGES, MicError, Microphone } from '../voice/mic.ts';
import { VoiceClient } from '../voice/client.ts';
import { showLevel, TailOverlay } from '../voice/plane.ts';
import { floatWav } from '../../shared/wav.ts';
import { mountMomentPlane } from '../views/mount.ts';
import { PARAMS, TRACK_COLOR } from '../views/colors.ts';
import { READOUT_SEPARATOR, ReadoutCanvas } from '../views/readout.ts';
import { LIVE_FIELDS, LIVE_ROW } from '../../shared/voice-protocol.ts';

function $(id: string): HTMLElement {
  const el = document.getElementById(id);
  if (!el) throw new Error(`#${id} is missing from the page`);
  return el;
}

/** Latencies kept as values for the test hook (the newest ones). */
const KEEP_LATENCIES = 4000;
/** Every latency of the session goes into a histogram of 0.1 ms bins up to 2 s (the last bin: beyond). */
const LATENCY_BIN_MS = 0.1;
const LATENCY_BINS = 20_000;
const GRID = 32;

const app = $('app');
const status = $('status');
const startButton = $('start') as HTMLButtonElement;
const stopButton = $('stop') as HTMLButtonElement;
const recordButton = $('record') as HTMLButtonElement;
const modelSelect = $('model') as HTMLSelectElement;
const voice = new VoiceClient();
const plane = mountMomentPlane($('moment-plane') as HTMLCanvasElement);
const tail = new TailOverlay($('moment-tail') as HTMLCanvasElement, TRACK_COLOR.point);
let mic: Microphone | null = null;
let lastStream: MediaStream | null = null;
let mouth: MouthCanvas | null = null;
let saved: StoredModel[] = [];
let lastMouth: [number, number, number, number] = [0, 0, 0, 0];
let drawnMouth: [number, number, number, number] | null = null;
let streamTime_s = 0;
/** Entry times of pulses received but not drawn yet. */
const undrawn: number[] = [];
const latencies_ms: number[] = [];
const latencyHistogram = new Uint32Array(LATENCY_BINS);
let latencyCount = 0;
let latencyMax_ms = -Infinity;
const frameIntervals_ms: number[] = [];
let lastFrame_ms = 0;
let framesSinceIntervalShown = 0;
/**
 * The readout as on the Animate page: its text drawn on a canvas, kept in the DOM only as the
 * canvas' fallback content (a text change in the page would lay it out, at 60 frames a second).
 */
const readoutView = new ReadoutCanvas($('readout-view') as HTMLCanvasElement, $('readout'));
let shownReadout = '';
/** Frames since the latency figure was last written (it is written a few times a second). */
let framesSinceLatencyShown = 0;
let shownLatency = '';
let dropped = {
  quanta: 0,
  dropped: 0,
  overwritten: 0,
  skipped: 0,
  backlog: 0,
  maxBacklog: 0,
  ringQuanta: 0,
  workerBusy_ms: 0,
  sampleRateHz: 0,
};
/** Smoothed mouth values per pulse, for the test hook (bounded). */
const history: { t_s: number; raw: number[]; smoothed: number[] }[] = [];

function percentile(v: number[], q: number): number {
  if (v.length === 0) return NaN;
  const s = [...v].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))]!;
}

function addLatency(ms: number): void {
  latencies_ms.push(ms);
  const bin = Math.min(LATENCY_BINS - 1, Math.max(0, Math.floor(ms / LATENCY_BIN_MS)));
  latencyHistogram[bin]!++;
  latencyCount++;
  if (ms > latencyMax_ms) latencyMax_ms = ms;
}

/** The latency below which a fraction `q` of the session's pulses fall (to the histogram's 0.1 ms). */
function latencyQuantile(q: number): number {
  if (latencyCount === 0) return NaN;
  const rank = Math.min(latencyCount - 1, Math.floor(q * latencyCount));
  let seen = 0;
  for (let b = 0; b < LATENCY_BINS; b++) {
    seen += latencyHistogram[b]!;
    if (seen > rank) return b === LATENCY_BINS - 1 ? latencyMax_ms : (b + 0.5) * LATENCY_BIN_MS;
  }
  return latencyMax_ms;
}

function resetLatencies(): void {
  undrawn.length = 0;
  latencies_ms.length = 0;
  latencyHistogram.fill(0);
  latencyCount = 0;
  latencyMax_ms = -Infinity;
}

function modelJson(): string | null {
  const id = modelSelect.value;
  return saved.find((m) => m.id === id)?.json ?? null;
}

async function refreshModels(): Promise<void> {
  const keep = modelSelect.value;
  saved = (await listModels()).models;
  const builtin = document.createElement('option');
  builtin.value = 'builtin';
  builtin.textContent = 'Built-in model';
  modelSelect.replaceChildren(
    builtin,
    ...saved.map((m) => {
      const o = document.createElement('option');
      o.value = m.id;
      o.textContent = m.name;
      return o;
    }),
  );
  modelSelect.value = saved.some((m) => m.id === keep) ? keep : 'builtin';
}

async function showModel(): Promise<void> {
  const json = modelJson();
  const v = await voice.request({ type: 'model-view', modelJson: json, gridNx: GRID, gridNy: GRID }, 'model-view');
  plane.setModel(v.view);
  tail.clear();
  if (mic) await voice.request({ type: 'set-model', modelJson: json }, 'ok');
}

function showProblem(e: unknown): void {
  $('mic-message').textContent = e instanceof MicError ? e.message : `${MIC_MESSAGES.failed} (${(e as Error).message})`;
  $('mic-problem').hidden = false;
  app.dataset['mic'] = e instanceof MicError ? e.problem : 'failed';
  status.textContent = 'The microphone is off.';
  setRunning(false);
}

function setRunning(on: boolean): void {
  startButton.disabled = on;
  stopButton.disabled = !on;
  recordButton.disabled = !on;
  if (!on) {
    recordButton.textContent = 'Record take';
    $('level-text').textContent = 'microphone off';
  }
}

async function start(): Promise<void> {
  if (mic) return;
  $('mic-problem').hidden = true;
  startButton.disabled = true;
  app.dataset['mic'] = 'opening';
  status.textContent = 'Opening the microphone…';
  try {
    const opened = await Microphone.open((lost) => {
      mic = null;
      void voice.request({ type: 'close-stream' }, 'ok').catch(() => undefined);
      showProblem(lost);
    });
    const channel = new MessageChannel();
    opened.connect(channel.port1);
    await voice.request(
      { type: 'open-stream', port: channel.port2, sampleRateHz: opened.sampleRateHz, modelJson: modelJson() },
      'ok',
    );
    mic = opened;
    lastStream = opened.stream;
    resetLatencies();
    history.length = 0;
    setRunning(true);
    app.dataset['mic'] = 'on';
    status.textContent = `Listening (${opened.sampleRateHz} Hz). Speak, and the mouth follows.`;
  } catch (e) {
    showProblem(e);
  }
}

async function stop(): Promise<void> {
  const m = mic;
  mic = null;
  m?.stop();
  await voice.request({ type: 'close-stream' }, 'ok').catch(() => undefined);
  setRunning(false);
  app.dataset['mic'] = 'off';
  status.textContent = 'The microphone is off.';
}

let recording = false;

async function toggleRecord(): Promise<void> {
  if (!mic) return;
  if (recording) {
    await voice.request({ type: 'record-stop' }, 'ok');
    return;
  }
  recording = true;
  recordButton.textContent = 'Stop recording';
  app.dataset['record'] = 'recording';
  status.textContent = 'Recording a take… press Stop recording to open it on the Animate page.';
  try {
    const r = await voice.request({ type: 'record-start', maxSeconds: 120, silenceStop_s: 0, sound: null, source: 'live' }, 'recorded');
    const name = `live take ${new Date().toISOString().replace(/[:.]/g, '-')}.wav`;
    const id = await saveTake(floatWav(r.samples, r.sampleRateHz), name);
    app.dataset['record'] = 'saved';
    status.textContent = 'Take saved; opening it on the Animate page…';
    await stop();
    location.href = `./index.html#take=${encodeURIComponent(id)}`;
  } catch (e) {
    status.textContent = `The take was not saved: ${(e as Error).message}`;
    app.dataset['record'] = 'failed';
  } finally {
    recording = false;
    recordButton.textContent = 'Record take';
  }
}

voice.onLive = (m) => {
  showLevel(m.levelDbfs, m.voiced, m.f0_hz);
  streamTime_s = m.stream_s;
  tail.pushRows(m.rows, m.count);
  for (let i = 0; i < m.count; i++) {
    const r = i * LIVE_FIELDS;
    undrawn.push(m.enteredAt_s[i]!);
    history.push({
      t_s: m.rows[r + LIVE_ROW.t_s]!,
      raw: Array.from(m.rows.subarray(r + LIVE_ROW.raw, r + LIVE_ROW.raw + 4)),
      smoothed: Array.from(m.rows.subarray(r + LIVE_ROW.smoothed, r + LIVE_ROW.smoothed + 4)),
    });
  }
  // Trimmed in chunks, not by one entry per pulse once full.
  if (history.length > 25_000) history.splice(0, history.length - 20_000);
  lastMouth = m.mouth;
};

voice.onStats = (s) => {
  dropped = {
    quanta: s.quanta,
    dropped: s.droppedQuanta,
    overwritten: s.overwrittenQuanta,
    skipped: s.skippedQuanta,
    backlog: s.backlogQuanta,
    maxBacklog: s.maxBacklogQuanta,
    ringQuanta: s.ringQuanta,
    workerBusy_ms: s.workerBusy_ms,
    sampleRateHz: mic?.sampleRateHz ?? 0,
  };
  const seconds = ((s.quanta * 128) / (mic?.sampleRateHz ?? 48000)).toFixed(0);
  $('dropped').textContent =
    `${s.droppedQuanta} of ${s.quanta} in ${seconds} s` +
    (s.droppedQuanta ? ` (${s.skippedQuanta} missed by the audio thread, ${s.overwrittenQuanta} not read in time)` : '');
  app.dataset['droppedQuanta'] = String(s.droppedQuanta);
};

function frame(now_ms: number): void {
  if (lastFrame_ms) {
    frameIntervals_ms.push(now_ms - lastFrame_ms);
    if (frameIntervals_ms.length > 600) frameIntervals_ms.shift();
  }
  lastFrame_ms = now_ms;
  const values = lastMouth;
  // A pose already on the canvas is not rendered again (the mouth rests while silent).
  if (mouth && (drawnMouth === null || values.some((v, i) => v !== drawnMouth![i]))) {
    mouth.draw({ jaw: values[0], flare: values[1], edges: values[2], corners: values[3] });
    drawnMouth = values;
  }
  const text = PARAMS.map((p, i) => `${p} ${values[i]!.toFixed(2)}`).join(READOUT_SEPARATOR);
  if (text !== shownReadout) {
    shownReadout = text;
    readoutView.show(text);
    const readout = $('readout');
    PARAMS.forEach((p, i) => readout.setAttribute(`data-${p}`, values[i]!.toFixed(4)));
  }
  if (mic && undrawn.length) {
    // The frame is drawn now: stamp it with the audio clock.
    const drawnAt_s = mic.context.currentTime;
    for (const entered of undrawn) addLatency((drawnAt_s - entered) * 1000);
    undrawn.length = 0;
    if (latencies_ms.length > 2 * KEEP_LATENCIES) latencies_ms.splice(0, latencies_ms.length - KEEP_LATENCIES);
  }
  if (latencyCount > 0 && ++framesSinceLatencyShown >= 15) {
    framesSinceLatencyShown = 0;
    const med = latencyQuantile(0.5);
    const p95 = latencyQuantile(0.95);
    const text = `median ${med.toFixed(1)} ms, 95 % ${p95.toFixed(1)} ms (${latencyCount} pulses)`;
    if (text !== shownLatency) {
      shownLatency = text;
      $('latency').textContent = text;
      app.dataset['latencyMedianMs'] = med.toFixed(2);
    }
  }
  // The median display frame, twice a second or so (it sorts the intervals).
  if (frameIntervals_ms.length > 10 && ++framesSinceIntervalShown >= 30) {
    framesSinceIntervalShown = 0;
    $('frame-interval').textContent = `${percentile(frameIntervals_ms, 0.5).toFixed(1)} ms`;
  }
  tail.draw(plane.plan, streamTime_s);
  requestAnimationFrame(frame);
}

window.__lipsurfLive = {
  latencies_ms: () => latencies_ms.slice(-KEEP_LATENCIES),
  latencySummary: () => ({
    count: latencyCount,
    median_ms: latencyQuantile(0.5),
    p95_ms: latencyQuantile(0.95),
    max_ms: latencyCount ? latencyMax_ms : NaN,
  }),
  frameIntervals_ms: () => [...frameIntervals_ms],
  dropped: () => ({ ...dropped }),
  history: () => history.map((h) => ({ ...h })),
  trackStates: () => lastStream?.getTracks().map((t) => t.readyState) ?? [],
};

async function main(): Promise<void> {
  startButton.addEventListener('click', () => void start());
  stopButton.addEventListener('click', () => void stop());
  recordButton.addEventListener('click', () => void toggleRecord());
  $('mic-retry').addEventListener('click', () => void start());
  modelSelect.addEventListener('change', () => void showModel());
  onModelsChanged(() => void refreshModels());
  window.addEventListener('pagehide', () => mic?.stop());
  requestAnimationFrame(frame);
  try {
    await voice.ready;
    mouth = await MouthCanvas.create($('mouth') as HTMLCanvasElement, 256);
    await refreshModels().catch(() => undefined);
    await showModel();
    app.dataset['state'] = 'idle';
    status.textContent = 'Ready. Press Start microphone.';
  } catch (e) {
    status.textContent = `The page could not start: ${(e as Error).message}`;
    app.dataset['state'] = 'error';
  }
}

void main();
