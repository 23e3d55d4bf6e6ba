import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { deinterleave, pcmWavLayout } from './wav-pcm.ts';

/** A WAV file: RIFF header, optional chunks before `fmt `, the format chunk, then `data`. */
function wav(o: {
  format?: number;
  channels: number;
  rate?: number;
  bits: number;
  data: Uint8Array;
  blockAlign?: number;
  extensibleSub?: number;
  before?: Uint8Array;
  declaredData?: number;
}): ArrayBuffer {
  const fmtSize = o.extensibleSub !== undefined ? 40 : 16;
  const before = o.before ?? new Uint8Array(0);
  const total = 12 + before.length + 8 + fmtSize + 8 + o.data.length;
  const bytes = new Uint8Array(total);
  const v = new DataView(bytes.buffer);
  const put = (at: number, s: string) => [...s].forEach((ch, i) => v.setUint8(at + i, ch.charCodeAt(0)));
  put(0, 'RIFF');
  v.setUint32(4, total - 8, true);
  put(8, 'WAVE');
  bytes.set(before, 12);
  let at = 12 + before.length;
  put(at, 'fmt ');
  v.setUint32(at + 4, fmtSize, true);
  v.setUint16(at + 8, o.extensibleSub !== undefined ? 0xfffe : (o.format ?? 1), true);
  v.setUint16(at + 10, o.channels, true);
  v.setUint32(at + 12, o.rate ?? 16000, true);
  const blockAlign = o.blockAlign ?? (o.channels * o.bits) / 8;
  v.setUint32(at + 16, (o.rate ?? 16000) * blockAlign, true);
  v.setUint16(at + 20, blockAlign, true);
  v.setUint16(at + 22, o.bits, true);
  if (o.extensibleSub !== undefined) {
    v.setUint16(at + 24, 22, true);
    v.setUint16(at + 32, o.extensibleSub, true);
  }
  at += 8 + fmtSize;
  put(at, 'data');
  v.setUint32(at + 4, o.declaredData ?? o.data.length, true);
  bytes.set(o.data, at + 8);
  return bytes.buffer;
}

const int16 = (values: number[]) => new Uint8Array(Int16Array.from(values).buffer);

describe('pcmWavLayout', () => {
  it('finds the data after other chunks, with its frame count', () => {
    const list = new Uint8Array([...'LIST'].map((c) => c.charCodeAt(0)).concat([3, 0, 0, 0, 1, 2, 3, 0]));
    const file = wav({ channels: 2, bits: 16, rate: 22050, data: int16([1, 2, 3, 4, 5, 6]), before: list });
    assert.deepEqual(pcmWavLayout(file, file.byteLength), {
      sampleRateHz: 22050,
      channels: 2,
      encoding: 'int',
      bitsPerSample: 16,
      dataOffset: 12 + 12 + 24 + 8,
      frames: 3,
    });
  });

  it('reads float and extensible files, and a truncated file to its last whole frame', () => {
    const float = wav({ format: 3, channels: 1, bits: 32, data: new Uint8Array(Float32Array.of(0.5, -0.25).buffer) });
    assert.equal(pcmWavLayout(float, float.byteLength)?.encoding, 'float');
    const ext = wav({ channels: 2, bits: 24, data: new Uint8Array(12), extensibleSub: 1 });
    assert.equal(pcmWavLayout(ext, ext.byteLength)?.frames, 2);
    // Declares 1000 bytes of data but holds 7: one whole 16-bit stereo frame.
    const cut = wav({ channels: 2, bits: 16, data: new Uint8Array(7), declaredData: 1000 });
    assert.equal(pcmWavLayout(cut, cut.byteLength)?.frames, 1);
  });

  it('leaves compressed, odd and broken files to the browser', () => {
    const cases = [
      wav({ format: 2, channels: 1, bits: 4, data: new Uint8Array(8) }), // ADPCM
      wav({ format: 3, channels: 1, bits: 64, data: new Uint8Array(16) }), // 64-bit float
      wav({ channels: 1, bits: 12, data: new Uint8Array(8) }),
      wav({ channels: 2, bits: 16, data: new Uint8Array(8), blockAlign: 6 }),
      wav({ channels: 0, bits: 16, data: new Uint8Array(8) }),
      wav({ channels: 1, bits: 16, data: new Uint8Array(1) }), // no whole frame
      wav({ channels: 2, bits: 16, data: new Uint8Array(8), extensibleSub: 2 }),
    ];
    for (const [i, file] of cases.entries()) assert.equal(pcmWavLayout(file, file.byteLength), null, `case ${i}`);
    const noData = wav({ channels: 1, bits: 16, data: new Uint8Array(0) }).slice(0, 36);
    assert.equal(pcmWavLayout(noData, noData.byteLength), null);
    assert.equal(pcmWavLayout(new TextEncoder().encode('not a wav file at all').buffer, 21), null);
  });
});

describe('deinterleave', () => {
  it('splits channels and scales each width to [-1, 1)', () => {
    const [l, r] = deinterleave({ channels: 2, encoding: 'int', bitsPerSample: 16 }, int16([-32768, 16384, 32767, -1]).buffer);
    assert.deepEqual([...l!], [-1, 32767 / 32768]);
    assert.deepEqual([...r!], [0.5, -1 / 32768]);
    const [u8] = deinterleave({ channels: 1, encoding: 'int', bitsPerSample: 8 }, Uint8Array.of(0, 128, 255).buffer);
    assert.deepEqual([...u8!], [-1, 0, 127 / 128]);
    // 24-bit little-endian: 0x800000 (most negative), 0x400000, 0xffffff (-1).
    const [i24] = deinterleave({ channels: 1, encoding: 'int', bitsPerSample: 24 }, Uint8Array.of(0, 0, 0x80, 0, 0, 0x40, 0xff, 0xff, 0xff).buffer);
    assert.deepEqual([...i24!], [-1, 0.5, -1 / 8388608]);
    const [i32] = deinterleave({ channels: 1, encoding: 'int', bitsPerSample: 32 }, Int32Array.of(-2147483648, 1 << 30).buffer);
    assert.deepEqual([...i32!], [-1, 0.5]);
    const [f] = deinterleave({ channels: 1, encoding: 'float', bitsPerSample: 32 }, Float32Array.of(0.25, -2).buffer);
    assert.deepEqual([...f!], [0.25, -2]);
  });

  it('drops a trailing partial frame', () => {
    const chans = deinterleave({ channels: 2, encoding: 'int', bitsPerSample: 16 }, new Uint8Array(6).buffer);
    assert.deepEqual(chans.map((c) => c.length), [1, 1]);
  });
});
