// Issue 8's bad-input matrix in the browser, through the Animate page's real drop: every input
// gives a clear message in the page's alert or a sensible animation (finite frames within the
// parameter ranges) — never a page error, a hang or a blank page. The same inputs as the
// native matrix (core/cli/tests/bad_input.rs), made here deterministically; each test prints
// its rows (input → outcome).

import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { ARCTIC, openApp } from './support.ts';
import { dropFile, guardThePage, settled, shownTimeline } from './drop-helpers.ts';

guardThePage();

const PCM = 1;
const FLOAT = 3;
const ALAW = 6;
const MULAW = 7;
const EXTENSIBLE = 0xfffe;
const RATE = 16_000;

interface WavSpec {
  tag: number;
  channels?: number;
  rate?: number;
  width: number;
  bits?: number;
  extra?: Buffer;
  dataSize?: number;
}

/** A WAV file with a hand-made header around `data`. */
function wavFile(spec: WavSpec, data: Buffer): Buffer {
  const channels = spec.channels ?? 1;
  const rate = spec.rate ?? RATE;
  const extra = spec.extra ?? Buffer.alloc(0);
  const block = spec.width * channels;
  const fmt = Buffer.alloc(16);
  fmt.writeUInt16LE(spec.tag, 0);
  fmt.writeUInt16LE(channels, 2);
  fmt.writeUInt32LE(rate, 4);
  fmt.writeUInt32LE((rate * block) >>> 0, 8);
  fmt.writeUInt16LE(block, 12);
  fmt.writeUInt16LE(spec.bits ?? 8 * spec.width, 14);
  const fmtChunk = Buffer.concat([Buffer.from('fmt '), u32(16 + extra.length), fmt, extra]);
  const dataChunk = Buffer.concat([Buffer.from('data'), u32(spec.dataSize ?? data.length), data]);
  const body = Buffer.concat([Buffer.from('WAVE'), fmtChunk, dataChunk]);
  return Buffer.concat([Buffer.from('RIFF'), u32(body.length), body]);
}

function u32(v: number): Buffer {
  const b = Buffer.alloc(4);
  b.writeUInt32LE(v >>> 0);
  return b;
}

function extensible(validBits: number, subTag: number): Buffer {
  const b = Buffer.alloc(24);
  b.writeUInt16LE(22, 0);
  b.writeUInt16LE(validBits, 2);
  b.writeUInt32LE(4, 4);
  b.writeUInt16LE(subTag, 8);
  Buffer.from([0, 0, 0, 0, 0x10, 0, 0x80, 0, 0, 0xaa, 0, 0x38, 0x9b, 0x71]).copy(b, 10);
  return b;
}

/** Samples in [-1, 1] as little-endian integers of `width` bytes (8-bit unsigned). */
function pcmBytes(x: Float32Array, width: number): Buffer {
  const out = Buffer.alloc(x.length * width);
  x.forEach((v, i) => {
    const c = Math.max(-1, Math.min(1, v));
    if (width === 1) out.writeUInt8(Math.round(c * 127) + 128, i);
    else if (width === 2) out.writeInt16LE(Math.round(c * 32767), 2 * i);
    else if (width === 3) out.writeIntLE(Math.round(c * 8_388_607), 3 * i, 3);
    else out.writeInt32LE(Math.round(c * 8_388_607) * 256, 4 * i);
  });
  return out;
}

function floatBytes(x: Float32Array): Buffer {
  return Buffer.from(x.buffer, x.byteOffset, x.byteLength);
}

/** G.711 A-law of one sample. */
function alaw(v: number): number {
  const s = Math.round(Math.max(-1, Math.min(1, v)) * 32767) >> 3;
  const [sign, m] = s >= 0 ? [0x80, s] : [0, -s - 1];
  let code: number;
  if (m < 32) code = m >> 1;
  else {
    const seg = Math.min(7, 31 - Math.clz32(m) - 4);
    code = (seg << 4) | ((m >> seg) & 0x0f);
  }
  return (code | sign) ^ 0x55;
}

/** G.711 µ-law of one sample. */
function mulaw(v: number): number {
  const s = Math.max(-32635, Math.min(32635, Math.round(Math.max(-1, Math.min(1, v)) * 32767)));
  const sign = s < 0 ? 0x80 : 0;
  const m = Math.abs(s) + 0x84;
  const exp = Math.max(0, 31 - Math.clz32(m) - 7);
  return ~(sign | (exp << 4) | ((m >> (exp + 3)) & 0x0f)) & 0xff;
}

/** Two seconds of the real speech fixture (16-bit mono 16 kHz, 44-byte header). */
function speech(): Float32Array {
  const pcm = readFileSync(ARCTIC).subarray(44);
  const n = Math.min(pcm.length >> 1, 2 * RATE);
  return Float32Array.from({ length: n }, (_, i) => pcm.readInt16LE(2 * i) / 32768);
}

/** A 140 Hz vowel (pulse train through 700 and 1200 Hz resonators), 1 s between 0.3 s silences. */
function vowel(rate: number): Float32Array {
  const pad = Math.round(0.3 * rate);
  const x = new Float64Array(2 * pad + rate);
  let phase = 0;
  for (let i = pad; i < pad + rate; i++) {
    phase += 140 / rate;
    if (phase >= 1) {
      phase -= 1;
      x[i] = 1;
    }
  }
  for (const [f, bw] of [
    [700, 130],
    [1200, 150],
  ] as const) {
    const r = Math.exp((-Math.PI * bw) / rate);
    const a1 = 2 * r * Math.cos((2 * Math.PI * f) / rate);
    let [y1, y2] = [0, 0];
    for (let i = 0; i < x.length; i++) {
      const y = x[i]! + a1 * y1 - r * r * y2;
      [y2, y1] = [y1, y];
      x[i] = y;
    }
  }
  const peak = x.reduce((m, v) => Math.max(m, Math.abs(v)), 0);
  return Float32Array.from(x, (v) => (0.7 * v) / peak);
}

function noise(n: number): Float32Array {
  let s = 7;
  return Float32Array.from({ length: n }, () => {
    s ^= s << 13;
    s ^= s >>> 17;
    s ^= s << 5;
    return (s >>> 0) / 0xffffffff * 2 - 1;
  });
}

function chords(rate: number): Float32Array {
  const notes = [
    [261.63, 329.63, 392.0],
    [349.23, 440.0, 523.25],
    [392.0, 493.88, 587.33],
  ];
  const len = Math.round(0.8 * rate);
  const out = new Float32Array(3 * len);
  notes.forEach((chord, k) => {
    for (let i = 0; i < len; i++) {
      const t = i / rate;
      let v = 0;
      for (const f of chord) for (let h = 1; h <= 5; h++) v += Math.sin(2 * Math.PI * f * h * t) / (h * h);
      out[k * len + i] = 0.15 * v * Math.exp(-2.5 * t);
    }
  });
  return out;
}

type Expect = 'animation' | RegExp;

interface Row {
  name: string;
  bytes: Buffer;
  expect: Expect;
}

/**
 * Drops each row's file on the page and checks its outcome: a message matching the row's
 * pattern, or a finished animation whose frames are finite and in range. Returns the rows as
 * "input → outcome" lines.
 */
async function dropAll(page: Page, rows: Row[]): Promise<string[]> {
  const lines: string[] = [];
  for (const row of rows) {
    await dropFile(page, { name: row.name, type: 'audio/wav', bytes: row.bytes });
    await settled(page);
    await expect(page.locator('#app')).toBeVisible();
    const state = await page.locator('#app').getAttribute('data-state');
    if (row.expect === 'animation') {
      const why = state === 'done' ? '' : await page.getByRole('alert').textContent({ timeout: 1000 }).catch(() => '');
      expect(state, `${row.name}: ${why}`).toBe('done');
      const t = await shownTimeline(page);
      expect(t.jaw.length, row.name).toBeGreaterThan(0);
      const inRange = (v: number[], lo: number) => v.every((x) => Number.isFinite(x) && x >= lo && x <= 1);
      expect(inRange(t.jaw, 0) && inRange(t.flare, -1) && inRange(t.edges, -1) && inRange(t.corners, -1), row.name).toBe(
        true,
      );
      const source = await page.evaluate(() => window.__lipsurf?.last?.source ?? '');
      const pulses = await page.getByTestId('pulse-count').textContent();
      lines.push(`${row.name} → animated: ${pulses} pulses, ${t.jaw.length} frames, max jaw ${Math.max(...t.jaw).toFixed(2)} (${source})`);
    } else {
      expect(state, row.name).toBe('error');
      const alert = page.getByRole('alert');
      await expect(alert, row.name).toHaveText(row.expect);
      lines.push(`${row.name} → message: ${(await alert.textContent())?.trim()}`);
    }
  }
  console.log(lines.join('\n'));
  return lines;
}

test.describe.configure({ timeout: 120_000 });

test('broken files: a message each', async ({ page }) => {
  await openApp(page);
  const x = speech();
  const pcm16 = wavFile({ tag: PCM, width: 2 }, pcmBytes(x, 2));
  const riffWrong = Buffer.from(pcm16);
  riffWrong.writeUInt32LE(12, 4);
  const streamed = Buffer.from(pcm16);
  streamed.writeUInt32LE(0xffffffff, 40);
  await dropAll(page, [
    { name: 'empty.wav', bytes: Buffer.alloc(0), expect: /is empty/ },
    { name: 'header-only.wav', bytes: pcm16.subarray(0, 44), expect: /.+/ },
    { name: 'truncated.wav', bytes: pcm16.subarray(0, pcm16.length / 3), expect: 'animation' },
    { name: 'riff-size-wrong.wav', bytes: riffWrong, expect: 'animation' },
    { name: 'data-size-unknown.wav', bytes: streamed, expect: 'animation' },
    {
      name: 'ten-hours-claimed.wav',
      bytes: wavFile({ tag: PCM, width: 2, dataSize: 10 * 3600 * RATE * 2 }, pcmBytes(x.subarray(0, RATE), 2)),
      expect: 'animation',
    },
    {
      name: 'picture.wav',
      bytes: Buffer.from('89504e470d0a1a0a0000000d494844520000001000000010080600000000', 'hex'),
      expect: /could not be decoded as audio/,
    },
    {
      name: 'mp3-in-wav.wav',
      bytes: wavFile({ tag: 0x55, width: 1, rate: 44_100 }, Buffer.alloc(400, 0xff)),
      expect: /mp3-in-wav\.wav could not be analysed: .*MP3/,
    },
  ]);
});

test('every encoding and channel count of the same speech animates', async ({ page }) => {
  await openApp(page);
  const x = speech();
  const cb0 = Buffer.alloc(2);
  const rows: Row[] = [
    { name: 'speech-8bit.wav', bytes: wavFile({ tag: PCM, width: 1 }, pcmBytes(x, 1)), expect: 'animation' },
    { name: 'speech-24bit.wav', bytes: wavFile({ tag: PCM, width: 3 }, pcmBytes(x, 3)), expect: 'animation' },
    { name: 'speech-float32.wav', bytes: wavFile({ tag: FLOAT, width: 4 }, floatBytes(x)), expect: 'animation' },
    {
      name: 'speech-alaw.wav',
      bytes: wavFile({ tag: ALAW, width: 1, extra: cb0 }, Buffer.from(Array.from(x, alaw))),
      expect: 'animation',
    },
    {
      name: 'speech-mulaw.wav',
      bytes: wavFile({ tag: MULAW, width: 1, extra: cb0 }, Buffer.from(Array.from(x, mulaw))),
      expect: 'animation',
    },
    {
      name: 'speech-extensible-24in32.wav',
      bytes: wavFile({ tag: EXTENSIBLE, width: 4, extra: extensible(24, PCM) }, pcmBytes(x, 4)),
      expect: 'animation',
    },
  ];
  for (const channels of [2, 3, 6, 8]) {
    const frames = new Float32Array(x.length * channels);
    x.forEach((v, i) => {
      for (let c = 0; c < channels; c++) frames[i * channels + c] = v * (1 - 0.08 * c);
    });
    rows.push({
      name: `speech-${channels}ch.wav`,
      bytes: wavFile({ tag: PCM, width: 2, channels }, pcmBytes(frames, 2)),
      expect: 'animation',
    });
  }
  const lines = await dropAll(page, rows);
  // Every one of them is read by the core's WAV reader (the CLI's samples), A-law and µ-law too.
  for (const line of lines) expect(line).toContain('(wav-reader)');
});

test('rates and signals: a sensible animation or a clear message', async ({ page }) => {
  await openApp(page);
  const x = speech();
  const wav16 = (samples: Float32Array, rate = RATE) => wavFile({ tag: PCM, width: 2, rate }, pcmBytes(samples, 2));
  const sine = Float32Array.from({ length: 2 * RATE }, (_, i) => 0.5 * Math.sin((2 * Math.PI * 1000 * i) / RATE));
  await dropAll(page, [
    { name: 'vowel-8khz.wav', bytes: wav16(vowel(8000), 8000), expect: 'animation' },
    { name: 'vowel-192khz.wav', bytes: wav16(vowel(192_000), 192_000), expect: 'animation' },
    { name: 'silence.wav', bytes: wav16(new Float32Array(3 * RATE)), expect: /no voiced speech/ },
    { name: 'white-noise.wav', bytes: wav16(noise(2 * RATE)), expect: /no voiced speech|^$/ },
    // A steady tone is not a voice (core/lib/src/pitch.rs, TONE_PEAK_FRACTION): no pulses.
    { name: 'sine-1khz.wav', bytes: wav16(sine), expect: /no voiced speech/ },
    { name: 'chords.wav', bytes: wav16(chords(44_100), 44_100), expect: 'animation' },
    { name: 'clipped.wav', bytes: wav16(x.map((v) => Math.max(-1, Math.min(1, 10 * v)))), expect: 'animation' },
    { name: 'dc-offset.wav', bytes: wav16(x.map((v) => 0.6 * v + 0.35)), expect: 'animation' },
  ]);
});

test('broken model files: a message each, the built-in model kept', async ({ page }) => {
  await openApp(page);
  await dropFile(page, ARCTIC);
  await settled(page);
  const doc = JSON.parse(readFileSync(new URL('../../core/lib/assets/builtin-model.json', import.meta.url), 'utf8'));
  const text = JSON.stringify(doc, null, 1);
  const withPoints = (f: (k: number) => number[][]) =>
    JSON.stringify({ ...doc, sounds: doc.sounds.map((s: object, k: number) => ({ ...s, points: f(k) })) });
  const cases: [string, string, RegExp][] = [
    ['truncated.json', text.slice(0, text.length / 2), /truncated/],
    ['nan.json', text.replace(String(doc.sounds[0].points[0][0]), 'NaN'), /NaN and Infinity are not numbers/],
    [
      'collinear.json',
      withPoints((k) => [0, 1, 2, 3].map((i) => [0.8 + 0.04 * (4 * k + i), 0.5 + 0.03 * (4 * k + i)])),
      /on one line/,
    ],
    [
      'one-point.json',
      JSON.stringify({ ...doc, sounds: [{ id: 'aa', pulses: 1, center: [1.5, 1.2], spread: [0, 0], points: [[1.5, 1.2]] }] }),
      /at least two sounds/,
    ],
    ['duplicates.json', withPoints(() => [[1.5, 1.2], [1.5, 1.2]]), /same point/],
    ['version-99.json', JSON.stringify({ ...doc, version: 99 }), /newer lipsurf \(version 99\)/],
  ];
  const lines: string[] = [];
  for (const [name, body, message] of cases) {
    await page.getByLabel('Model file').setInputFiles({ name, mimeType: 'application/json', buffer: Buffer.from(body) });
    const alert = page.getByRole('alert');
    await expect(alert).toContainText(name);
    await expect(alert).toHaveText(message);
    await expect(page.getByLabel('Model', { exact: true })).toHaveValue('builtin');
    lines.push(`${name} → message: ${(await alert.textContent())?.trim()}`);
  }
  console.log(lines.join('\n'));
  expect((await shownTimeline(page)).jaw.length).toBeGreaterThan(0);
});
