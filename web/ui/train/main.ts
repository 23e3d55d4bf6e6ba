// The Train page: a guided session through the eight sounds, each take analysed as it comes
// in (its pulses in the moment plane in the sound's colour, its problems in words), the model
// built by the facade's Trainer (the steps of `lipsurf train`), its surfaces and a test mouth
// that follows the voice, editable Table 1 values, and saved models.

import { MouthCanvas } from '../lipsurf.ts';
import { MIC_MESSAGES, MicError, Microphone } from '../voice/mic.ts';
import { VoiceClient } from '../voice/client.ts';
import { SOUND_IDS, TailOverlay, robustStats, showLevel, takesView, type PlanePoints } from '../voice/plane.ts';
import { floatWav } from '../../shared/wav.ts';
import { mountHeatMap, mountMomentPlane } from '../views/mount.ts';
import { PARAMS, SOUND_WORDS, TRACK_COLOR, soundColor } from '../views/colors.ts';
import { LIVE_FIELDS, LIVE_ROW, type TakeSummary, type TrainReportJson } from '../../shared/voice-protocol.ts';
import { ModelsPanel } from './models-ui.ts';
import { allTakes, deleteTake, putTake, type SessionTake } from './session-store.ts';

/**
 * Longest take (3 s; `?take_s=` changes it, for quick tests); a take also ends after
 * SILENCE_STOP_S of silence once the voice was heard.
 */
const TAKE_MAX_S = Math.min(10, Math.max(0.5, Number(new URLSearchParams(location.search).get('take_s')) || 3));
const SILENCE_STOP_S = 0.8;
/** Sounds with a usable take needed before a model can be built (the trainer's minimum). */
const MIN_SOUNDS = 2;
const GRID = 64;

interface Prompt {
  id: string;
  word: string;
  /** The letters of the word that make the sound: [start, end). */
  mark: [number, number];
  hint: string;
}

const PROMPTS: Prompt[] = [
  { id: 'aa', word: 'calm', mark: [1, 2], hint: 'Hold the vowel steadily, “aaah”, for two seconds, or say the word slowly.' },
  { id: 'ee', word: 'team', mark: [1, 3], hint: 'Hold the vowel steadily, “eeee”, or say the word slowly.' },
  { id: 'oo', word: 'zoom', mark: [1, 3], hint: 'Hold the vowel steadily, “oooo”, or say the word slowly.' },
  { id: 'ey', word: 'name', mark: [1, 2], hint: 'Hold the vowel, “ay”, or say the word slowly.' },
  { id: 'ae', word: 'jam', mark: [1, 2], hint: 'Hold the vowel steadily, “aaa” as in jam, or say the word.' },
  { id: 'o', word: 'foam', mark: [1, 3], hint: 'Hold the vowel, “oh”, or say the word slowly.' },
  { id: 'z', word: 'easy', mark: [2, 3], hint: 'Say the word, or hold a voiced buzz “zzzz” (voice on, not a hiss).' },
  { id: 'zh', word: 'pleasure', mark: [4, 5], hint: 'Say the word, or hold the voiced buzz of its middle, “zhhh”.' },
];

interface Take {
  session: SessionTake;
  summary: TakeSummary;
}

interface Built {
  json: string;
  report: TrainReportJson;
  build_ms: number;
  /** Parameter-table rows the speaker changed, re-applied after a rebuild. */
  edits: Map<string, [number, number, number, number]>;
}

function $(id: string): HTMLElement {
  const el = document.getElementById(id);
  if (!el) throw new Error(`#${id} is missing from the page`);
  return el;
}

const app = $('app');
const status = $('status');
const voice = new VoiceClient();
const plane = mountMomentPlane($('moment-plane') as HTMLCanvasElement);
const tail = new TailOverlay($('moment-tail') as HTMLCanvasElement, TRACK_COLOR.point);
const heat = PARAMS.map((p) => mountHeatMap($(`surface-${p}`) as HTMLCanvasElement, p));
const models = new ModelsPanel(voice);
const takes: Take[] = [];
let built: Built | null = null;
let mic: Microphone | null = null;
let recording: { sound: string; stop: () => void } | null = null;
let mouth: MouthCanvas | null = null;
/** Live pulses of the take being recorded (trainer's analysis), for the plane. */
let liveTake: { sound: string; mean: number[]; variance: number[] } | null = null;
let preview: { values: [number, number, number, number]; until_ms: number } | null = null;
let lastMouth: [number, number, number, number] = [0, 0, 0, 0];
let streamTime_s = 0;

// --- sounds -------------------------------------------------------------------------------

const soundItems = new Map<string, { li: HTMLLIElement; record: HTMLButtonElement; takes: HTMLUListElement }>();

function recordName(p: Prompt): string {
  return `Record ${p.id} (${p.word})`;
}

function renderPrompts(): void {
  const list = $('sounds');
  for (const p of PROMPTS) {
    const li = document.createElement('li');
    li.style.setProperty('--sound', soundColor(p.id));
    li.dataset['sound'] = p.id;
    const word = document.createElement('p');
    word.className = 'word';
    const mark = document.createElement('mark');
    mark.textContent = p.word.slice(p.mark[0], p.mark[1]);
    word.append(`${p.id} — `, p.word.slice(0, p.mark[0]), mark, p.word.slice(p.mark[1]));
    const hint = document.createElement('p');
    hint.className = 'hint';
    hint.textContent = p.hint;
    const record = document.createElement('button');
    record.type = 'button';
    record.textContent = recordName(p);
    record.addEventListener('click', () => void toggleRecording(p));
    const takeList = document.createElement('ul');
    takeList.className = 'takes';
    takeList.setAttribute('aria-label', `Takes of ${p.id}`);
    li.append(word, hint, record, takeList);
    list.append(li);
    soundItems.set(p.id, { li, record, takes: takeList });
  }
}

function renderTakes(sound: string): void {
  const item = soundItems.get(sound);
  if (!item) return;
  const mine = takes.filter((t) => t.session.sound === sound);
  item.takes.replaceChildren(
    ...mine.map((t, k) => {
      const li = document.createElement('li');
      const s = t.summary;
      const steady = s.steady[0] >= 0 ? s.steady[1] - s.steady[0] : 0;
      const text = document.createElement('span');
      text.textContent = `Take ${k + 1}: ${s.duration_s.toFixed(1)} s, ${s.t_s.length} pulses, ${steady} steady`;
      li.append(text);
      if (s.problem) {
        const bad = document.createElement('span');
        bad.className = 'bad';
        bad.textContent = `— unusable: ${s.problem}`;
        li.append(bad);
      }
      const play = document.createElement('button');
      play.type = 'button';
      play.textContent = 'Play';
      play.setAttribute('aria-label', `Play take ${k + 1} of ${sound}`);
      play.addEventListener('click', () => playTake(t));
      const discard = document.createElement('button');
      discard.type = 'button';
      discard.textContent = 'Discard';
      discard.setAttribute('aria-label', `Discard take ${k + 1} of ${sound}`);
      discard.addEventListener('click', () => void discardTake(t));
      li.append(play, discard);
      return li;
    }),
  );
  item.li.dataset['takes'] = String(mine.length);
  item.li.dataset['usable'] = String(mine.filter((t) => !t.summary.problem).length);
}

let player: AudioContext | null = null;

function playTake(t: Take): void {
  player ??= new AudioContext();
  const s = t.session;
  const buffer = player.createBuffer(1, s.samples.length, s.sampleRateHz);
  buffer.copyToChannel(new Float32Array(s.samples), 0);
  const src = player.createBufferSource();
  src.buffer = buffer;
  src.connect(player.destination);
  void player.resume();
  src.start();
}

async function discardTake(t: Take): Promise<void> {
  const i = takes.indexOf(t);
  if (i < 0) return;
  takes.splice(i, 1);
  await voice.request({ type: 'remove-take', takeId: t.summary.takeId }, 'ok');
  await deleteTake(t.session.id);
  renderTakes(t.session.sound);
  takesChanged();
}

// --- the plane and the summary -------------------------------------------------------------

function steadyPoints(t: Take): PlanePoints {
  const s = t.summary;
  const [a, b] = s.steady[0] >= 0 ? s.steady : [0, 0];
  return { sound: s.sound, mean_khz: s.mean_khz.subarray(a, b), variance_khz2: s.variance_khz2.subarray(a, b) };
}

function showTakesPlane(): void {
  if (built) return; // the model's own clusters are shown then
  const points = takes.filter((t) => !t.summary.problem).map(steadyPoints);
  if (liveTake) points.push({ sound: liveTake.sound, mean_khz: liveTake.mean, variance_khz2: liveTake.variance });
  plane.setModel(points.length ? takesView(points) : null);
}

function usableSounds(): string[] {
  return SOUND_IDS.filter((s) => takes.some((t) => t.session.sound === s && !t.summary.problem));
}

function renderSummary(): void {
  const body = $('summary').querySelector('tbody')!;
  const rows: HTMLTableRowElement[] = [];
  const fromReport = built ? new Map(built.report.sounds.map((s) => [s.sound, s])) : null;
  for (const id of SOUND_IDS) {
    const mine = takes.filter((t) => t.session.sound === id);
    if (mine.length === 0) continue;
    const tr = document.createElement('tr');
    tr.dataset['sound'] = id;
    const r = fromReport?.get(id);
    let cells: string[];
    if (r) {
      const o = r.overlaps[0];
      cells = [
        `${id} (${SOUND_WORDS[id] ?? ''})`,
        String(r.takes_used),
        String(r.pulses_used),
        `${r.center[0].toFixed(3)}, ${r.center[1].toFixed(3)}`,
        `±${r.spread[0].toFixed(3)}, ±${r.spread[1].toFixed(3)}`,
        o ? `${Math.round(o.fraction * 100)} % with ${o.sound}` : '–',
      ];
    } else {
      const pts = mine.filter((t) => !t.summary.problem).map(steadyPoints);
      const m = pts.flatMap((p) => Array.from(p.mean_khz));
      const v = pts.flatMap((p) => Array.from(p.variance_khz2));
      const sm = robustStats(m);
      const sv = robustStats(v);
      cells = [
        `${id} (${SOUND_WORDS[id] ?? ''})`,
        String(pts.length),
        String(m.length),
        m.length ? `${sm.center.toFixed(3)}, ${sv.center.toFixed(3)}` : '–',
        m.length ? `±${sm.spread.toFixed(3)}, ±${sv.spread.toFixed(3)}` : '–',
        'after building',
      ];
    }
    for (const c of cells) {
      const td = document.createElement('td');
      td.textContent = c;
      tr.append(td);
    }
    tr.dataset['pulses'] = cells[2]!;
    rows.push(tr);
  }
  body.replaceChildren(...rows);
  const warnings: string[] = built
    ? built.report.warnings
    : takes
        .filter((t) => t.summary.problem)
        .map((t) => `A take of ${t.session.sound} is unusable: ${t.summary.problem}`);
  $('warnings').replaceChildren(
    ...warnings.map((w) => {
      const li = document.createElement('li');
      li.textContent = w;
      return li;
    }),
  );
}

function takesChanged(): void {
  const ready = usableSounds().length;
  ($('build') as HTMLButtonElement).disabled = ready < MIN_SOUNDS || recording !== null;
  if (built) {
    $('build-status').textContent = 'The takes changed since the model was built: build it again to use them.';
  } else {
    $('build-status').textContent =
      ready < MIN_SOUNDS
        ? `${ready} of 8 sounds recorded; at least ${MIN_SOUNDS} are needed to build a model.`
        : `${ready} of 8 sounds recorded${ready < 8 ? ' (all eight give the best model)' : ''}.`;
  }
  showTakesPlane();
  renderSummary();
  app.dataset['takes'] = String(takes.length);
  app.dataset['sounds'] = usableSounds().join(' ');
}

// --- recording -----------------------------------------------------------------------------

function showMicProblem(e: unknown): void {
  const message = e instanceof MicError ? e.message : `${MIC_MESSAGES.failed} (${(e as Error).message})`;
  $('mic-message').textContent = message;
  $('mic-problem').hidden = false;
  app.dataset['mic'] = e instanceof MicError ? e.problem : 'failed';
  $('level-text').textContent = 'microphone off';
}

async function ensureMic(): Promise<Microphone> {
  if (mic && !mic.isStopped) return mic;
  $('mic-problem').hidden = true;
  app.dataset['mic'] = 'opening';
  const opened = await Microphone.open((lost) => {
    mic = null;
    recording?.stop();
    showMicProblem(lost);
  });
  const channel = new MessageChannel();
  opened.connect(channel.port1);
  await voice.request(
    { type: 'open-stream', port: channel.port2, sampleRateHz: opened.sampleRateHz, modelJson: built?.json ?? null },
    'ok',
  );
  mic = opened;
  app.dataset['mic'] = 'on';
  return opened;
}

async function toggleRecording(p: Prompt): Promise<void> {
  if (recording) {
    if (recording.sound === p.id) recording.stop();
    return;
  }
  try {
    await ensureMic();
  } catch (e) {
    showMicProblem(e);
    return;
  }
  const item = soundItems.get(p.id)!;
  const n = takes.filter((t) => t.session.sound === p.id).length + 1;
  const source = `${p.id} take ${n}`;
  liveTake = { sound: p.id, mean: [], variance: [] };
  recording = { sound: p.id, stop: () => void voice.request({ type: 'record-stop' }, 'ok').catch(() => undefined) };
  for (const [id, it] of soundItems) it.record.disabled = id !== p.id;
  item.record.textContent = `Stop recording ${p.id} (${p.word})`;
  app.dataset['state'] = 'recording';
  status.textContent = `Recording ${p.id} (${p.word})… it stops by itself after ${TAKE_MAX_S} s or when you fall silent.`;
  try {
    const r = await voice.request(
      { type: 'record-start', maxSeconds: TAKE_MAX_S, silenceStop_s: SILENCE_STOP_S, sound: p.id, source },
      'recorded',
    );
    if (!r.take) throw new Error('the take was not analysed');
    const session: SessionTake = {
      id: crypto.randomUUID(),
      sound: p.id,
      source,
      sampleRateHz: r.sampleRateHz,
      samples: r.samples,
      savedAt_ms: Date.now(),
    };
    await putTake(session);
    takes.push({ session, summary: r.take });
    status.textContent = r.take.problem
      ? `That take of ${p.id} cannot be used: ${r.take.problem}. Record it again.`
      : `Recorded ${p.id}: ${r.take.t_s.length} pulses.`;
  } catch (e) {
    status.textContent = `The take was not recorded: ${(e as Error).message}`;
  } finally {
    recording = null;
    liveTake = null;
    for (const [, it] of soundItems) it.record.disabled = false;
    item.record.textContent = recordName(p);
    renderTakes(p.id);
    takesChanged();
    app.dataset['state'] = 'idle';
    if (built === null && usableSounds().length === 8) void build();
  }
}

// --- live messages -------------------------------------------------------------------------

voice.onLive = (m) => {
  showLevel(m.levelDbfs, m.voiced, m.f0_hz);
  streamTime_s = m.stream_s;
  if (liveTake && m.takeCount > 0) {
    for (let i = 0; i < m.takeCount; i++) {
      liveTake.mean.push(m.takeRows[i * LIVE_FIELDS + LIVE_ROW.mean_khz]!);
      liveTake.variance.push(m.takeRows[i * LIVE_FIELDS + LIVE_ROW.variance_khz2]!);
    }
    showTakesPlane();
  }
  if (built) tail.pushRows(m.rows, m.count);
  lastMouth = m.mouth;
};

function frame(): void {
  const now = performance.now();
  const values = preview && now < preview.until_ms ? preview.values : lastMouth;
  if (mouth && built) {
    mouth.draw({ jaw: values[0], flare: values[1], edges: values[2], corners: values[3] });
    $('readout').textContent = PARAMS.map((p, i) => `${p} ${values[i]!.toFixed(2)}`).join('  ');
  }
  tail.draw(built ? plane.plan : null, streamTime_s);
  requestAnimationFrame(frame);
}

// --- building ------------------------------------------------------------------------------

async function applyModel(json: string): Promise<void> {
  if (!built) return;
  built.json = json;
  const v = await voice.request({ type: 'model-view', modelJson: json, gridNx: GRID, gridNy: GRID }, 'model-view');
  plane.setModel(v.view);
  for (const h of heat) h.setModel(v.view);
  if (mic && !mic.isStopped) await voice.request({ type: 'set-model', modelJson: json }, 'ok');
  tail.clear();
}

async function build(): Promise<void> {
  const button = $('build') as HTMLButtonElement;
  button.disabled = true;
  app.dataset['build'] = 'busy';
  try {
    const name = ($('model-name') as HTMLInputElement).value;
    const r = await voice.request({ type: 'train', name }, 'trained');
    const edits = built?.edits ?? new Map<string, [number, number, number, number]>();
    built = { json: r.modelJson, report: r.report, build_ms: r.build_ms, edits };
    let json = r.modelJson;
    for (const [sound, values] of edits) {
      json = (await voice.request({ type: 'edit-params', modelJson: json, sound, values }, 'edited')).modelJson;
    }
    $('built').hidden = false;
    mouth ??= await MouthCanvas.create($('mouth') as HTMLCanvasElement, 256);
    await applyModel(json);
    renderParams();
    renderSummary();
    $('build-status').textContent =
      `Model built in ${r.build_ms.toFixed(1)} ms from ${takes.length} takes. ` +
      (mic ? 'The test mouth follows your voice.' : 'Record a take or press a Record button to try it with your voice.');
    ($('save') as HTMLButtonElement).disabled = false;
    app.dataset['build'] = 'done';
    app.dataset['buildMs'] = r.build_ms.toFixed(2);
    app.dataset['warmUpMs'] = r.warmUp_ms.toFixed(1);
  } catch (e) {
    $('build-status').textContent = `The model could not be built: ${(e as Error).message}`;
    app.dataset['build'] = 'failed';
  } finally {
    button.disabled = usableSounds().length < MIN_SOUNDS;
  }
}

const RANGES: Record<string, [number, number]> = { jaw: [0, 1], flare: [-1, 1], edges: [-1, 1], corners: [-1, 1] };

function renderParams(): void {
  if (!built) return;
  const doc = JSON.parse(built.json) as { parameters: Record<string, { jaw: number; flare: number; edges: number; corners: number }> };
  const body = $('params').querySelector('tbody')!;
  const order = [...SOUND_IDS, 'silence'].filter((s) => doc.parameters[s]);
  body.replaceChildren(
    ...order.map((sound) => {
      const tr = document.createElement('tr');
      const th = document.createElement('th');
      th.scope = 'row';
      th.textContent = sound === 'silence' ? 'silence' : `${sound} (${SOUND_WORDS[sound] ?? ''})`;
      tr.append(th);
      const row = doc.parameters[sound]!;
      const inputs = PARAMS.map((p) => {
        const input = document.createElement('input');
        input.type = 'number';
        input.step = '0.05';
        input.min = String(RANGES[p]![0]);
        input.max = String(RANGES[p]![1]);
        input.value = String(Math.round(row[p] * 1000) / 1000);
        input.setAttribute('aria-label', `${p} of ${sound}`);
        const td = document.createElement('td');
        td.append(input);
        tr.append(td);
        return input;
      });
      const onChange = () => void editRow(sound, inputs);
      for (const i of inputs) i.addEventListener('change', onChange);
      return tr;
    }),
  );
}

async function editRow(sound: string, inputs: HTMLInputElement[]): Promise<void> {
  if (!built) return;
  const values = inputs.map((i, k) => {
    const [lo, hi] = RANGES[PARAMS[k]!]!;
    const v = Number(i.value);
    return Number.isFinite(v) ? Math.min(hi, Math.max(lo, v)) : 0;
  }) as [number, number, number, number];
  inputs.forEach((i, k) => (i.value = String(values[k])));
  try {
    const r = await voice.request({ type: 'edit-params', modelJson: built.json, sound, values }, 'edited');
    built.edits.set(sound, values);
    await applyModel(r.modelJson);
    preview = { values, until_ms: performance.now() + 2000 };
    $('build-status').textContent = `Changed the mouth of ${sound}; the surfaces were rebuilt.`;
  } catch (e) {
    $('build-status').textContent = `That value was refused: ${(e as Error).message}`;
  }
}

async function saveBuilt(): Promise<void> {
  if (!built) return;
  const button = $('save') as HTMLButtonElement;
  button.disabled = true;
  app.dataset['save'] = 'busy';
  try {
    await models.save(($('model-name') as HTMLInputElement).value, built.json);
    app.dataset['save'] = 'done';
  } catch (e) {
    $('build-status').textContent = `The model was not saved: ${(e as Error).message}`;
    app.dataset['save'] = 'failed';
  } finally {
    button.disabled = false;
  }
}

// --- start-up ------------------------------------------------------------------------------

async function restoreSession(): Promise<void> {
  const { takes: stored, damaged } = await allTakes();
  for (const s of stored) {
    const r = await voice.request(
      { type: 'add-take', sound: s.sound, samples: new Float32Array(s.samples), sampleRateHz: s.sampleRateHz, source: s.source },
      'take',
    );
    takes.push({ session: s, summary: r.take });
  }
  for (const p of PROMPTS) renderTakes(p.id);
  if (stored.length) status.textContent = `Restored ${stored.length} takes of this session.`;
  if (damaged) status.textContent += ` ${damaged} damaged takes were skipped.`;
}

function base64(bytes: ArrayBuffer): string {
  const u8 = new Uint8Array(bytes);
  let s = '';
  for (let i = 0; i < u8.length; i += 0x8000) s += String.fromCharCode(...u8.subarray(i, i + 0x8000));
  return btoa(s);
}

window.__lipsurfTrain = {
  takeWavs: () =>
    takes.map((t) => ({
      sound: t.session.sound,
      source: t.session.source,
      wavBase64: base64(floatWav(t.session.samples, t.session.sampleRateHz)),
    })),
  modelJson: () => built?.json ?? null,
  buildMs: () => built?.build_ms ?? null,
  rebuildMs: async (n) => {
    const out: number[] = [];
    for (let i = 0; i < n; i++) out.push((await voice.request({ type: 'train', name: 'timing' }, 'trained')).build_ms);
    return out;
  },
};

async function start(): Promise<void> {
  renderPrompts();
  $('build').addEventListener('click', () => void build());
  $('save').addEventListener('click', () => void saveBuilt());
  $('mic-retry').addEventListener('click', () => {
    $('mic-problem').hidden = true;
    void ensureMic().then(
      () => (status.textContent = 'The microphone is on.'),
      (e: unknown) => showMicProblem(e),
    );
  });
  window.addEventListener('pagehide', () => mic?.stop());
  requestAnimationFrame(frame);
  try {
    await voice.ready;
    await restoreSession();
    await models.loaded;
    takesChanged();
    status.textContent ||= 'Ready. Press a Record button and make the sound.';
    if (status.textContent === 'Loading the analysis module…') status.textContent = 'Ready. Press a Record button and make the sound.';
    app.dataset['state'] = 'idle';
  } catch (e) {
    status.textContent = `The page could not start: ${(e as Error).message}`;
    app.dataset['state'] = 'error';
  }
}

void start();
