// The canonical 44-byte header of a 16-bit PCM WAV file, for the scripts that write their
// own inputs (bench.mjs, long-memory.mjs).

/** Header of `channels` × 16-bit PCM at `rateHz` whose data chunk claims `dataBytes`. */
export function wavHeader(rateHz, dataBytes, channels = 1) {
  const h = Buffer.alloc(44);
  h.write('RIFF', 0, 'latin1');
  h.writeUInt32LE(36 + dataBytes, 4);
  h.write('WAVEfmt ', 8, 'latin1');
  h.writeUInt32LE(16, 16);
  h.writeUInt16LE(1, 20);
  h.writeUInt16LE(channels, 22);
  h.writeUInt32LE(rateHz, 24);
  h.writeUInt32LE(rateHz * 2 * channels, 28);
  h.writeUInt16LE(2 * channels, 32);
  h.writeUInt16LE(16, 34);
  h.write('data', 36, 'latin1');
  h.writeUInt32LE(dataBytes, 40);
  return h;
}
