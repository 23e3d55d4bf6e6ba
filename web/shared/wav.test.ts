import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { readWavHeader } from './audio.ts';
import { syntheticVowel } from './synthetic.ts';
import { monoWav } from './wav.ts';

describe('monoWav', () => {
  const samples = new Float32Array([0, 0.5, -0.25, 1, -1, 1.5, -2, 1e-6]);

  it('writes a float WAV whose header and samples read back exactly', () => {
    const bytes = monoWav(samples, 48_000, 'float32');
    assert.deepEqual(readWavHeader(bytes), { channels: 1, sampleRateHz: 48_000, bitsPerSample: 32 });
    assert.equal(bytes.byteLength, 44 + 4 * samples.length);
    assert.equal(new DataView(bytes).getUint16(20, true), 3);
    assert.deepEqual(new Float32Array(bytes, 44), samples);
  });

  it('writes 16-bit PCM rounded to the nearest step and clipped to full scale', () => {
    const bytes = monoWav(samples, 44_100, 'pcm16');
    assert.deepEqual(readWavHeader(bytes), { channels: 1, sampleRateHz: 44_100, bitsPerSample: 16 });
    const v = new DataView(bytes);
    assert.equal(v.getUint16(20, true), 1);
    assert.equal(v.getUint32(28, true), 2 * 44_100); // byte rate
    assert.equal(v.getUint32(40, true), 2 * samples.length);
    const pcm = Array.from({ length: samples.length }, (_, i) => v.getInt16(44 + 2 * i, true));
    assert.deepEqual(pcm, [0, 16384, -8192, 32767, -32767, 32767, -32767, 0]);
  });
});

describe('syntheticVowel', () => {
  it('has the length asked for and a peak of 0.3', () => {
    const x = syntheticVowel([730, 1090, 2440], 0.5, 16_000);
    assert.equal(x.length, 8000);
    const peak = x.reduce((m, v) => Math.max(m, Math.abs(v)), 0);
    assert.ok(Math.abs(peak - 0.3) < 1e-6, `peak ${peak}`);
  });

  it('repeats at its pitch period', () => {
    // Past the resonators' onset the signal is periodic: 16 kHz / 125 Hz = 128 samples.
    const x = syntheticVowel([500, 1500], 0.5, 16_000, 125);
    for (let i = 4000; i < 4200; i++) assert.ok(Math.abs(x[i]! - x[i + 128]!) < 1e-4, `sample ${i}`);
  });
});
