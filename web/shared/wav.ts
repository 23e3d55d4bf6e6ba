// Mono WAV files made in the browser: 32-bit float for captured takes, so the exact samples the
// page analysed reach the Animate page and the CLI unchanged (the core's reader takes float
// WAV), and 16-bit PCM, the encoding most dialogue files have (the analysis worker's warm-up).

export type WavEncoding = 'float32' | 'pcm16';

/** A canonical 44-byte-header WAV file of `samples` (clipped to ±1 for PCM). */
export function monoWav(samples: Float32Array, sampleRateHz: number, encoding: WavEncoding): ArrayBuffer {
  const bytesPerSample = encoding === 'float32' ? 4 : 2;
  const dataBytes = samples.length * bytesPerSample;
  const bytes = new ArrayBuffer(44 + dataBytes);
  const v = new DataView(bytes);
  const text = (at: number, s: string) => {
    for (let i = 0; i < s.length; i++) v.setUint8(at + i, s.charCodeAt(i));
  };
  text(0, 'RIFF');
  v.setUint32(4, 36 + dataBytes, true);
  text(8, 'WAVE');
  text(12, 'fmt ');
  v.setUint32(16, 16, true);
  v.setUint16(20, encoding === 'float32' ? 3 : 1, true); // IEEE float or PCM
  v.setUint16(22, 1, true);
  v.setUint32(24, sampleRateHz, true);
  v.setUint32(28, sampleRateHz * bytesPerSample, true);
  v.setUint16(32, bytesPerSample, true);
  v.setUint16(34, 8 * bytesPerSample, true);
  text(36, 'data');
  v.setUint32(40, dataBytes, true);
  if (encoding === 'float32') {
    new Float32Array(bytes, 44).set(samples);
  } else {
    for (let i = 0; i < samples.length; i++) {
      const x = Math.max(-1, Math.min(1, samples[i]!));
      v.setInt16(44 + 2 * i, Math.round(x * 32767), true);
    }
  }
  return bytes;
}

/** A 32-bit float mono WAV of `samples`. */
export function floatWav(samples: Float32Array, sampleRateHz: number): ArrayBuffer {
  return monoWav(samples, sampleRateHz, 'float32');
}
