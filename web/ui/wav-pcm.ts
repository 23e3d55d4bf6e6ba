// A plain PCM or float WAV file decoded for playback a slice at a time, so a long file never
// blocks the page. The browser's decodeAudioData reads the whole file into one ArrayBuffer and
// builds the AudioBuffer on the page's thread when it resolves: for a 10-minute stereo file
// that is two main-thread tasks of 40-50 ms of CPU each. Here the file is read in slices of
// a few hundred kilobytes and each slice's samples are copied into the AudioBuffer by channel.
// Anything unusual (compressed formats, odd block sizes, no data chunk) is left to the browser.

/** Where a WAV file's samples are and how they are stored. */
export interface PcmWavLayout {
  sampleRateHz: number;
  channels: number;
  /** 'int' for PCM (8-bit unsigned, 16/24/32-bit signed), 'float' for 32-bit IEEE float. */
  encoding: 'int' | 'float';
  bitsPerSample: number;
  /** Byte offset of the first sample and the whole frames' bytes from there (the file may be shorter than declared). */
  dataOffset: number;
  frames: number;
}

import { readWavHeader } from '../shared/audio.ts';
import { mayReadInSlices, readsInSlices } from '../shared/protocol.ts';

const WAVE_FORMAT_PCM = 1;
const WAVE_FORMAT_IEEE_FLOAT = 3;
const WAVE_FORMAT_EXTENSIBLE = 0xfffe;

/**
 * The layout of a WAV file from its first bytes (`head`, which must reach the `data` chunk's
 * header) and its size in bytes, or null when it is not a WAV file this decoder reads as is.
 */
export function pcmWavLayout(head: ArrayBuffer, fileBytes: number): PcmWavLayout | null {
  const view = new DataView(head);
  const tag = (offset: number) =>
    offset + 4 <= view.byteLength
      ? String.fromCharCode(view.getUint8(offset), view.getUint8(offset + 1), view.getUint8(offset + 2), view.getUint8(offset + 3))
      : '';
  if (tag(0) !== 'RIFF' || tag(8) !== 'WAVE') return null;
  let fmt: { format: number; channels: number; rate: number; blockAlign: number; bits: number } | null = null;
  let offset = 12;
  while (offset + 8 <= view.byteLength) {
    const id = tag(offset);
    const size = view.getUint32(offset + 4, true);
    if (id === 'fmt ') {
      if (size < 16 || offset + 8 + 16 > view.byteLength) return null;
      let format = view.getUint16(offset + 8, true);
      if (format === WAVE_FORMAT_EXTENSIBLE) {
        // The sub-format GUID's first two bytes hold the real format tag.
        if (size < 40 || offset + 8 + 26 > view.byteLength) return null;
        format = view.getUint16(offset + 8 + 24, true);
      }
      fmt = {
        format,
        channels: view.getUint16(offset + 10, true),
        rate: view.getUint32(offset + 12, true),
        blockAlign: view.getUint16(offset + 20, true),
        bits: view.getUint16(offset + 22, true),
      };
    } else if (id === 'data') {
      if (!fmt) return null;
      const { format, channels, rate, blockAlign, bits } = fmt;
      const int = format === WAVE_FORMAT_PCM && [8, 16, 24, 32].includes(bits);
      const float = format === WAVE_FORMAT_IEEE_FLOAT && bits === 32;
      if (!(int || float) || channels < 1 || channels > 32 || rate <= 0) return null;
      if (blockAlign !== (channels * bits) / 8) return null;
      const dataOffset = offset + 8;
      const available = Math.max(0, Math.min(size, fileBytes - dataOffset));
      const frames = Math.floor(available / blockAlign);
      if (frames === 0) return null;
      return { sampleRateHz: rate, channels, encoding: float ? 'float' : 'int', bitsPerSample: bits, dataOffset, frames };
    }
    offset += 8 + size + (size % 2);
  }
  return null;
}

/**
 * De-interleaves `bytes` (whole frames of `layout`) into one Float32Array per channel, in
 * [-1, 1): 8-bit samples are unsigned around 128, wider ones signed, scaled by 2^(bits-1).
 */
export function deinterleave(
  layout: Pick<PcmWavLayout, 'channels' | 'encoding' | 'bitsPerSample'>,
  bytes: ArrayBuffer,
): Float32Array<ArrayBuffer>[] {
  const { channels, bitsPerSample: bits } = layout;
  const bytesPerSample = bits / 8;
  const frames = Math.floor(bytes.byteLength / (channels * bytesPerSample));
  const out = Array.from({ length: channels }, () => new Float32Array(frames));
  const view = new DataView(bytes);
  for (let c = 0; c < channels; c++) {
    const dst = out[c]!;
    let at = c * bytesPerSample;
    const step = channels * bytesPerSample;
    if (layout.encoding === 'float') {
      for (let i = 0; i < frames; i++, at += step) dst[i] = view.getFloat32(at, true);
    } else if (bits === 16) {
      for (let i = 0; i < frames; i++, at += step) dst[i] = view.getInt16(at, true) / 32768;
    } else if (bits === 24) {
      for (let i = 0; i < frames; i++, at += step) {
        const v = view.getUint8(at) | (view.getUint8(at + 1) << 8) | (view.getInt8(at + 2) << 16);
        dst[i] = v / 8388608;
      }
    } else if (bits === 32) {
      for (let i = 0; i < frames; i++, at += step) dst[i] = view.getInt32(at, true) / 2147483648;
    } else {
      for (let i = 0; i < frames; i++, at += step) dst[i] = (view.getUint8(at) - 128) / 128;
    }
  }
  return out;
}

/** Frames decoded per slice (a few ms of work: 1 MiB of 16-bit stereo). */
export const WAV_SLICE_FRAMES = 1 << 18;

/**
 * The AudioBuffer of a WAV file of `layout`, read and converted a slice at a time (each slice
 * its own task), or null when the browser refuses a buffer of that rate or size.
 */
export async function decodeWavInSlices(file: Blob, layout: PcmWavLayout, sliceFrames = WAV_SLICE_FRAMES): Promise<AudioBuffer | null> {
  let buffer: AudioBuffer;
  try {
    buffer = new AudioBuffer({ numberOfChannels: layout.channels, length: layout.frames, sampleRate: layout.sampleRateHz });
  } catch {
    return null;
  }
  const frameBytes = (layout.channels * layout.bitsPerSample) / 8;
  for (let first = 0; first < layout.frames; first += sliceFrames) {
    const count = Math.min(sliceFrames, layout.frames - first);
    const start = layout.dataOffset + first * frameBytes;
    const bytes = await file.slice(start, start + count * frameBytes).arrayBuffer();
    deinterleave(layout, bytes).forEach((samples, c) => buffer.copyToChannel(samples, c, first));
  }
  return buffer;
}

/** Bytes read for a header (as the worker reads them). */
const HEAD_BYTES = 64 * 1024;

/**
 * Whether the lipsurf worker reads the WAV file `file` in slices (protocol.ts: readsInSlices),
 * and so sends back no samples to play: the page then decodes the file itself, beside the
 * analysis. A file too small to be long is answered without reading anything; for the formats
 * `pcmWavLayout` does not read (A-law, µ-law, 64-bit float) the length is estimated from the
 * header's rate and sample size (a wrong guess only changes who decodes the playback audio).
 */
export async function readInSlicesByWorker(file: Blob): Promise<boolean> {
  if (!readsInSlices(file.size, Infinity, 1)) return false;
  const head = await file.slice(0, HEAD_BYTES).arrayBuffer();
  const layout = pcmWavLayout(head, file.size);
  if (layout) return readsInSlices(file.size, layout.frames, layout.sampleRateHz);
  return mayReadInSlices(file.size, readWavHeader(head));
}
