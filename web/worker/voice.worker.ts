// The voice worker of the Train and Live pages: microphone blocks from the capture worklet
// (over a MessagePort the page hands over) go through the facade's LiveVoice — pulses, mouth
// values through the model, the causal smoother — and the results go to the page. It also
// records takes, trains (the facade's Trainer: the same steps as `lipsurf train`), validates
// model documents and gives the views their model data.

import init, {
  Analyzer,
  live_max_pulses_per_call,
  live_pulse_fields,
  LiveVoice,
  Model,
  model_with_params,
  ModelView,
  Trainer,
  type TakeAnalysis,
} from '../pkg/lipsurf_wasm.js';
import type { CaptureBlock, CaptureReturn, CaptureStats } from '../shared/capture-ring.ts';
import type { ModelViewColumns } from '../shared/protocol.ts';
import { syntheticVowel } from '../shared/synthetic.ts';
import { modelViewColumns } from './model-view-columns.ts';
import {
  LIVE_FIELDS,
  voiceTransferables,
  type FromVoiceWorker,
  type TakeSummary,
  type ToVoiceWorker,
  type TrainReportJson,
} from '../shared/voice-protocol.ts';

declare const self: DedicatedWorkerGlobalScope;

/** A 'live' message goes out with every new pulse, otherwise after this many blocks (~11 ms at 48 kHz). */
const QUIET_BLOCKS_PER_MESSAGE = 4;
/** Below this level (dBFS) a block counts as silence for the auto-stop. */
const SILENCE_DBFS = -45;

function post(message: FromVoiceWorker): void {
  self.postMessage(message, voiceTransferables(message) as Transferable[]);
}

function fail(id: number | null, e: unknown): void {
  post({ type: 'error', id, message: e instanceof Error ? e.message : String(e) });
}

/** The trainer's analysis settings (the defaults), for showing a take's pulses as the trainer sees them. */
let trainerSettingsJson = '';

const ready = init({ module_or_path: new URL('../pkg/lipsurf_wasm_bg.wasm', import.meta.url) }).then(() => {
  if (live_pulse_fields() !== LIVE_FIELDS) throw new Error('the WASM module and the page disagree on the live row size');
  const a = new Analyzer(undefined);
  trainerSettingsJson = a.settings_json();
  a.free();
});

/** Formants (Hz) of the synthetic vowels the warm-up trains on. */
const WARM_VOWELS: [string, number, number, number][] = [
  ['aa', 730, 1090, 2440],
  ['ee', 270, 2290, 3010],
  ['oo', 300, 870, 2240],
];
const WARM_RATE_HZ = 48_000;

/**
 * Runs the live pipeline and a whole training once on synthetic vowels, right after start-up
 * while the page waits for the speaker: the browser compiles WebAssembly functions on their
 * first call and optimises them once they have run, so without this the first microphone
 * blocks and the first model build pay for it (first build on a fresh page, load 12 on 2
 * cores: median 78 ms of 6 without, 19 ms with). The results are thrown away; the time it
 * took is kept for the page's figures.
 */
let warmUp_ms = NaN;
function warmUp(): void {
  const t0 = performance.now();
  const live = new LiveVoice(undefined, WARM_RATE_HZ, undefined);
  const rows = new Float64Array(live_max_pulses_per_call() * LIVE_FIELDS);
  const mouth = new Float32Array(4);
  const warmTrainer = new Trainer('warm-up');
  try {
    for (const [sound, ...formants] of WARM_VOWELS) {
      const x = syntheticVowel(formants, 0.8, WARM_RATE_HZ);
      if (sound === 'aa') for (let i = 0; i + 128 <= x.length; i += 128) live.push(x.subarray(i, i + 128), rows, mouth);
      warmTrainer.add_take(sound, x, WARM_RATE_HZ, 'warm-up').free();
    }
    warmTrainer.build('warm-up').free();
    warmUp_ms = performance.now() - t0;
  } catch (e) {
    // What ran is compiled all the same; the figure stays NaN, so the bench shows it failed.
    console.warn(`voice worker warm-up: ${e instanceof Error ? e.message : String(e)}`);
  } finally {
    live.free();
    warmTrainer.free();
  }
}

interface Recording {
  id: number;
  buffer: Float32Array;
  filled: number;
  sound: string | null;
  source: string;
  silenceStop_s: number;
  heardVoice: boolean;
  silentFrames: number;
  /** For a training take: its pulses as the trainer's analysis sees them, live. */
  takeLive: LiveVoice | null;
}

interface Stream {
  port: MessagePort;
  rateHz: number;
  live: LiveVoice;
  rows: Float64Array;
  mouth: Float32Array;
  /** Rows gathered since the last 'live' message. */
  pending: Float64Array;
  pendingEntered: Float64Array;
  pendingCount: number;
  /** A training take's live pulse rows since the last message. */
  takeRows: Float64Array;
  takeCount: number;
  takeMouth: Float32Array;
  quietBlocks: number;
  levelDbfs: number;
  blockEnteredAt_s: number;
  recording: Recording | null;
  /** Time spent on the stream's blocks (analysis, model, messages out), ms. */
  busy_ms: number;
  /** Scratch arrays for blocks by length (see blockSamples). */
  scratch: Map<number, Float32Array>;
  /** Buffers waiting to go back to the worklet (one reused message and transfer list). */
  returning: { message: CaptureReturn; transfer: ArrayBuffer[] };
}

let stream: Stream | null = null;
let trainer: Trainer | null = null;
let modelView: { json: string | null; view: ModelView } | null = null;

function liveVoice(modelJson: string | null, rateHz: number, analysisJson?: string): LiveVoice {
  return new LiveVoice(modelJson ?? undefined, rateHz, analysisJson);
}

function openStream(port: MessagePort, rateHz: number, modelJson: string | null): void {
  closeStream();
  const maxRows = live_max_pulses_per_call();
  const s: Stream = {
    port,
    rateHz,
    live: liveVoice(modelJson, rateHz),
    rows: new Float64Array(maxRows * LIVE_FIELDS),
    mouth: new Float32Array(4),
    pending: new Float64Array(4 * maxRows * LIVE_FIELDS),
    pendingEntered: new Float64Array(4 * maxRows),
    pendingCount: 0,
    takeRows: new Float64Array(4 * maxRows * LIVE_FIELDS),
    takeCount: 0,
    takeMouth: new Float32Array(4),
    quietBlocks: 0,
    levelDbfs: -Infinity,
    blockEnteredAt_s: 0,
    recording: null,
    busy_ms: 0,
    scratch: new Map(),
    returning: { message: { type: 'return', buffers: [] }, transfer: [] },
  };
  stream = s;
  port.onmessage = (event: MessageEvent<CaptureBlock | CaptureStats>) => {
    const m = event.data;
    if (m.type === 'samples') {
      const t0 = performance.now();
      try {
        onBlock(s, m);
      } finally {
        s.busy_ms += performance.now() - t0;
        // The buffer goes back to the worklet's pool whatever happened, in batches.
        giveBack(s, m.samples);
      }
    } else if (m.type === 'stats') {
      post({
        type: 'capture-stats',
        quanta: m.quanta,
        droppedQuanta: m.droppedQuanta,
        overwrittenQuanta: m.overwrittenQuanta,
        skippedQuanta: m.skippedQuanta,
        blocksSent: m.blocksSent,
        backlogQuanta: m.backlogQuanta,
        maxBacklogQuanta: m.maxBacklogQuanta,
        ringQuanta: m.ringQuanta,
        rowsOverflowed: s.live.overflowed,
        workerBusy_ms: s.busy_ms,
      });
    }
  };
}

/**
 * Buffers go back to the worklet RETURN_BATCH at a time: each message costs the audio thread
 * a task between two quanta, and the pool (32) has room for the few held here.
 */
const RETURN_BATCH = 8;

function giveBack(s: Stream, buffer: Float32Array): void {
  const r = s.returning;
  r.message.buffers.push(buffer);
  r.transfer.push(buffer.buffer as ArrayBuffer);
  if (r.message.buffers.length >= RETURN_BATCH) {
    s.port.postMessage(r.message, r.transfer);
    r.message.buffers.length = 0;
    r.transfer.length = 0;
  }
}

function closeStream(): void {
  if (!stream) return;
  stream.port.onmessage = null;
  stream.port.close();
  if (stream.recording) finishRecording(stream, 'stopped');
  stream.live.free();
  stream = null;
}

function blockLevelDbfs(x: Float32Array): number {
  let sum = 0;
  for (let i = 0; i < x.length; i++) sum += x[i]! * x[i]!;
  return 10 * Math.log10(sum / Math.max(1, x.length) + 1e-12);
}

/**
 * The block's samples as an array of their own length: the block fills the front of its
 * pooled buffer (one quantum normally, more after a stall), so they are copied into a scratch
 * array of that size, made once per size, instead of a new view per block.
 */
function blockSamples(s: Stream, block: CaptureBlock): Float32Array {
  const { samples, frames } = block;
  if (frames === samples.length) return samples;
  let x = s.scratch.get(frames);
  if (!x) s.scratch.set(frames, (x = new Float32Array(frames)));
  for (let i = 0; i < frames; i++) x[i] = samples[i]!;
  return x;
}

function onBlock(s: Stream, block: CaptureBlock): void {
  const x = blockSamples(s, block);
  const n = s.live.push(x, s.rows, s.mouth);
  const level = blockLevelDbfs(x);
  s.levelDbfs = Math.max(s.levelDbfs, level);
  s.blockEnteredAt_s = block.enteredAt_s;
  // Entry time of the sample that completed each pulse: quanta advance the context clock by
  // 128 frames each, so it is the newest quantum's time minus the quanta between them. The
  // pulse's end is placed from the end of the input so far (LiveVoice's clock), which stays
  // right when quanta were lost before this block.
  const blockEnd = block.startFrame + x.length;
  const streamEnd_s = s.live.time_s;
  const rows = s.rows;
  const pending = s.pending;
  for (let i = 0; i < n && s.pendingCount < s.pendingEntered.length; i++) {
    const r = i * LIVE_FIELDS;
    const framesAfter = Math.max(0, Math.floor((streamEnd_s - rows[r]! - rows[r + 1]!) * s.rateHz));
    const lastFrame = Math.max(block.startFrame, blockEnd - 1 - framesAfter);
    const quantaBack = Math.floor((blockEnd - 1) / 128) - Math.floor(lastFrame / 128);
    const to = s.pendingCount * LIVE_FIELDS;
    for (let k = 0; k < LIVE_FIELDS; k++) pending[to + k] = rows[r + k]!;
    s.pendingEntered[s.pendingCount] = block.enteredAt_s - (quantaBack * 128) / s.rateHz;
    s.pendingCount++;
  }
  const rec = s.recording;
  if (rec) {
    const room = rec.buffer.length - rec.filled;
    rec.buffer.set(room >= x.length ? x : x.subarray(0, room), rec.filled);
    rec.filled += Math.min(room, x.length);
    if (rec.takeLive) {
      const k = rec.takeLive.push(x, s.rows, s.takeMouth);
      const room = s.takeRows.length / LIVE_FIELDS - s.takeCount;
      const count = Math.min(k, room) * LIVE_FIELDS;
      const to = s.takeCount * LIVE_FIELDS;
      for (let j = 0; j < count; j++) s.takeRows[to + j] = s.rows[j]!;
      s.takeCount += Math.min(k, room);
      if (k > 0) s.quietBlocks = QUIET_BLOCKS_PER_MESSAGE;
    }
    if (s.live.voiced) rec.heardVoice = true;
    rec.silentFrames = level < SILENCE_DBFS || !s.live.voiced ? rec.silentFrames + x.length : 0;
    if (rec.filled >= rec.buffer.length) finishRecording(s, 'time');
    else if (rec.silenceStop_s > 0 && rec.heardVoice && rec.silentFrames >= rec.silenceStop_s * s.rateHz) {
      finishRecording(s, 'silence');
    }
  }
  s.quietBlocks++;
  if (s.pendingCount > 0 || s.quietBlocks >= QUIET_BLOCKS_PER_MESSAGE) flushLive(s);
}

function flushLive(s: Stream): void {
  const m = s.mouth;
  post({
    type: 'live',
    rows: s.pending.slice(0, s.pendingCount * LIVE_FIELDS),
    count: s.pendingCount,
    takeRows: s.takeRows.slice(0, s.takeCount * LIVE_FIELDS),
    takeCount: s.takeCount,
    enteredAt_s: s.pendingEntered.slice(0, s.pendingCount),
    mouth: [m[0]!, m[1]!, m[2]!, m[3]!],
    levelDbfs: s.levelDbfs,
    voiced: s.live.voiced,
    f0_hz: s.live.f0_hz,
    stream_s: s.live.time_s,
    blockEnteredAt_s: s.blockEnteredAt_s,
    recording: s.recording !== null,
  });
  s.pendingCount = 0;
  s.takeCount = 0;
  s.quietBlocks = 0;
  s.levelDbfs = -Infinity;
}

function summary(t: TakeAnalysis): TakeSummary {
  const problem = t.problem ?? null;
  const out: TakeSummary = {
    takeId: t.id,
    sound: t.sound,
    duration_s: t.duration_s,
    t_s: t.pulses_t_s(),
    period_s: t.pulses_period_s(),
    mean_khz: t.pulses_mean_khz(),
    variance_khz2: t.pulses_variance_khz2(),
    steady: [t.steady_start, t.steady_end],
    problem,
  };
  t.free();
  return out;
}

function addTake(sound: string, samples: Float32Array, rateHz: number, source: string): TakeSummary {
  trainer ??= new Trainer('');
  return summary(trainer.add_take(sound, samples, rateHz, source));
}

function finishRecording(s: Stream, ended: 'time' | 'silence' | 'stopped'): void {
  const rec = s.recording;
  if (!rec) return;
  s.recording = null;
  rec.takeLive?.free();
  const samples = rec.buffer.slice(0, rec.filled);
  let take: TakeSummary | null = null;
  try {
    if (rec.sound !== null) take = addTake(rec.sound, samples, s.rateHz, rec.source);
  } catch (e) {
    fail(rec.id, e);
    return;
  }
  post({ type: 'recorded', id: rec.id, samples, sampleRateHz: s.rateHz, ended, take });
}

function modelViewOf(json: string | null, nx: number, ny: number): ModelViewColumns {
  if (!modelView || modelView.json !== json) {
    const view = new ModelView(json ?? undefined);
    modelView?.view.free();
    modelView = { json, view };
  }
  return modelViewColumns(modelView.view, nx, ny);
}

async function handle(m: ToVoiceWorker): Promise<void> {
  await ready;
  switch (m.type) {
    case 'open-stream':
      openStream(m.port as MessagePort, m.sampleRateHz, m.modelJson);
      post({ type: 'ok', id: m.id });
      break;
    case 'close-stream':
      closeStream();
      post({ type: 'ok', id: m.id });
      break;
    case 'set-model': {
      if (stream) {
        const next = liveVoice(m.modelJson, stream.rateHz);
        stream.live.free();
        stream.live = next;
      }
      post({ type: 'ok', id: m.id });
      break;
    }
    case 'record-start': {
      if (!stream) throw new Error('the microphone is not open');
      if (stream.recording) finishRecording(stream, 'stopped');
      const seconds = Math.min(120, Math.max(0.2, m.maxSeconds));
      stream.recording = {
        id: m.id,
        buffer: new Float32Array(Math.round(seconds * stream.rateHz)),
        filled: 0,
        sound: m.sound,
        source: m.source,
        silenceStop_s: m.silenceStop_s,
        heardVoice: false,
        silentFrames: 0,
        takeLive: m.sound === null ? null : liveVoice(null, stream.rateHz, trainerSettingsJson),
      };
      break;
    }
    case 'record-stop':
      if (stream) finishRecording(stream, 'stopped');
      post({ type: 'ok', id: m.id });
      break;
    case 'add-take':
      post({ type: 'take', id: m.id, take: addTake(m.sound, m.samples, m.sampleRateHz, m.source) });
      break;
    case 'remove-take':
      trainer?.remove_take(m.takeId);
      post({ type: 'ok', id: m.id });
      break;
    case 'train': {
      if (!trainer) throw new Error('record at least one take before building a model');
      const t0 = performance.now();
      const result = trainer.build(m.name);
      const build_ms = performance.now() - t0;
      const report = JSON.parse(result.report_json) as TrainReportJson;
      post({
        type: 'trained',
        id: m.id,
        modelJson: result.model_json,
        report,
        reportText: result.report_text,
        build_ms,
        warmUp_ms,
      });
      result.free();
      break;
    }
    case 'validate-model': {
      try {
        const model = Model.from_json(m.json);
        post({ type: 'validated', id: m.id, ok: true, name: model.name, json: m.json });
        model.free();
      } catch (e) {
        post({ type: 'validated', id: m.id, ok: false, message: e instanceof Error ? e.message : String(e) });
      }
      break;
    }
    case 'model-view':
      post({ type: 'model-view', id: m.id, view: modelViewOf(m.modelJson, m.gridNx, m.gridNy) });
      break;
    case 'edit-params': {
      const [jaw, flare, edges, corners] = m.values;
      post({ type: 'edited', id: m.id, modelJson: model_with_params(m.modelJson, m.sound, jaw, flare, edges, corners) });
      break;
    }
    default: {
      const never: never = m;
      throw new Error(`unknown request ${JSON.stringify(never)}`);
    }
  }
}

self.onmessage = (event: MessageEvent<ToVoiceWorker>) => {
  const m = event.data;
  handle(m).catch((e: unknown) => fail(m.id, e));
};

ready.then(
  () => {
    post({ type: 'ready' });
    setTimeout(warmUp, 0);
  },
  (e: unknown) => fail(null, e),
);
