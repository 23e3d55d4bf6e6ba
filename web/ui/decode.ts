// Turns a picked or dropped file into what the lipsurf engine and the player need, without
// blocking the page: a WAV file goes to the worker as the File itself (read and decoded by the
// core there) while the browser decodes it for playback on its own thread; any other format
// is decoded by the browser and mixed to mono in slices.

import { mixToMonoInto, readWavHeader } from '../shared/audio.ts';
import type { AudioInput, PcmAudio } from './lipsurf.ts';
import { decodeWavInSlices, pcmWavLayout } from './wav-pcm.ts';

/** Rate used for formats whose own rate cannot be read from a header. */
const FALLBACK_RATE_HZ = 48_000;
/** The range of rates a BaseAudioContext accepts in every current browser. */
const CONTEXT_RATE_HZ = { min: 8_000, max: 96_000 } as const;
/** Bytes read to find a WAV file's `fmt ` chunk (after any LIST/bext chunks before it). */
const HEADER_BYTES = 64 * 1024;
/** Frames mixed between yields to the event loop (a few ms of work). */
export const MIX_SLICE_FRAMES = 1 << 19;

export class UserFacingError extends Error {}

export interface OpenedAudio extends AudioInput {
  /**
   * The browser's decoding, all channels as the file has them, for playback; null when only
   * the core can read it. Started on the first call (a mono WAV file may never need it).
   */
  decode(): Promise<AudioBuffer | null>;
  /** A mono WAV file: the core's samples of it are its playback audio as it is. */
  monoWav: boolean;
}

const nextTask = () => new Promise<void>((resolve) => setTimeout(resolve, 0));

/** Mono samples of `audio` (channels averaged, as the core mixes), made a slice at a time. */
export async function monoInSlices(audio: AudioBuffer, sliceFrames = MIX_SLICE_FRAMES): Promise<PcmAudio> {
  const channels = Array.from({ length: audio.numberOfChannels }, (_, c) => audio.getChannelData(c));
  const out = new Float32Array(audio.length);
  for (let first = 0; first < out.length; first += sliceFrames) {
    if (first > 0) await nextTask();
    const last = Math.min(out.length, first + sliceFrames);
    mixToMonoInto(
      channels.map((c) => c.subarray(first, last)),
      out.subarray(first, last),
    );
  }
  return { samples: out, sampleRateHz: audio.sampleRate };
}

/**
 * Starts reading `file`. A plain PCM or float WAV file is decoded for playback a slice at a
 * time (wav-pcm.ts: decodeAudioData would take two long main-thread tasks for a long file);
 * for anything else the browser's decoder (`decodeAudioData`) checks that the file is audio
 * and decodes every format it knows, at the WAV file's own rate when known so nothing is
 * resampled twice. A WAV file also travels as itself to the worker, whose core WAV reader
 * gives the CLI's samples exactly; the decoded mono samples are only made when needed.
 */
export async function openAudio(file: File): Promise<OpenedAudio> {
  if (file.size === 0) throw new UserFacingError(`“${file.name}” is empty.`);
  const head = await file.slice(0, HEADER_BYTES).arrayBuffer();
  const header = readWavHeader(head);
  const headerRate = header?.sampleRateHz ?? 0;
  const rateFits = headerRate >= CONTEXT_RATE_HZ.min && headerRate <= CONTEXT_RATE_HZ.max;
  const rate = rateFits ? headerRate : FALLBACK_RATE_HZ;
  // A plain PCM/float WAV file at a rate the browser decodes to as is: read in slices here.
  const layout = rateFits ? pcmWavLayout(head, file.size) : null;
  let decoded: Promise<AudioBuffer | null> | null = null;
  const browserDecode = () =>
    file
      .arrayBuffer()
      .then((bytes) => new OfflineAudioContext(1, 1, rate).decodeAudioData(bytes))
      .then(
        (audio): AudioBuffer | null => audio,
        () => {
          if (header === null) {
            throw new UserFacingError(`“${file.name}” could not be decoded as audio. Is it an audio file?`);
          }
          return null;
        },
      );
  const decode = () =>
    (decoded ??= (layout ? decodeWavInSlices(file, layout) : Promise.resolve(null)).then(
      (audio) => audio ?? browserDecode(),
      () => browserDecode(),
    ));
  const pcm = async (): Promise<PcmAudio | null> => {
    const audio = await decode();
    if (audio === null) return null;
    if (audio.length === 0) throw new UserFacingError(`“${file.name}” holds no audio.`);
    return monoInSlices(audio);
  };
  return { wav: header ? file : null, pcm, decode, monoWav: header?.channels === 1 };
}
