// WAV files of captured samples: 32-bit float, mono, so the exact samples the page analysed
// reach the Animate page and the CLI unchanged (the core's reader takes float WAV).

export function floatWav(samples: Float32Array, sampleRateHz: number): ArrayBuffer {
  const bytes = new ArrayBuffer(44 + samples.length * 4);
  const v = new DataView(bytes);
  const text = (at: number, s: string) => {
    for (let i = 0; i < s.length; i++) v.setUint8(at + i, s.charCodeAt(i));
  };
  text(0, 'RIFF');
  v.setUint32(4, 36 + samples.length * 4, true);
  text(8, 'WAVE');
  text(12, 'fmt ');
  v.setUint32(16, 16, true);
  v.setUint16(20, 3, true); // IEEE float
  v.setUint16(22, 1, true);
  v.setUint32(24, sampleRateHz, true);
  v.setUint32(28, sampleRateHz * 4, true);
  v.setUint16(32, 4, true);
  v.setUint16(34, 32, true);
  text(36, 'data');
  v.setUint32(40, samples.length * 4, true);
  new Float32Array(bytes, 44).set(samples);
  return bytes;
}
