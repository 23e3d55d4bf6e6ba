// The video export with WebCodecs: every animation frame drawn by the core renderer and
// encoded as VP8 (VP9 where VP8 is missing), the audio rendered offline at 48 kHz and encoded
// as Opus, both muxed by webm.ts. Nothing runs in real time, so a file of any length takes
// what the encoders need, and the video lasts exactly its frames: N = ceil(duration × fps).

import { frameParamsInto, MouthCanvas, type MouthParams, type Timeline } from './lipsurf.ts';
import { muxWebm, type WebmChunk } from './webm.ts';

/** Opus in WebCodecs runs at 48 kHz. */
const OPUS_RATE_HZ = 48_000;
/** Samples per AudioData handed to the encoder (20 ms, one Opus frame). */
const AUDIO_BLOCK = 960;
/** Frames queued in the video encoder before the page waits for it (bounds memory and tasks). */
const MAX_QUEUE = 6;
/** A key frame every this many seconds. */
const KEY_EVERY_S = 2;

const nextTask = () => new Promise<void>((resolve) => setTimeout(resolve, 0));

function bytesOf(chunk: EncodedVideoChunk | EncodedAudioChunk): Uint8Array<ArrayBuffer> {
  const data = new Uint8Array(chunk.byteLength);
  chunk.copyTo(data);
  return data;
}

/** The first VP8/VP9 configuration this browser encodes at `size`, or null. */
async function videoConfig(sizePx: number, fps: number): Promise<{ config: VideoEncoderConfig; codec: 'V_VP8' | 'V_VP9' } | null> {
  if (typeof VideoEncoder === 'undefined') return null;
  for (const [codec, name] of [['vp8', 'V_VP8'], ['vp09.00.10.08', 'V_VP9']] as const) {
    const config: VideoEncoderConfig = { codec, width: sizePx, height: sizePx, framerate: fps, bitrate: 1_000_000 };
    const support = await VideoEncoder.isConfigSupported(config).catch(() => null);
    if (support?.supported) return { config, codec: name };
  }
  return null;
}

async function audioConfig(channels: number): Promise<AudioEncoderConfig | null> {
  if (typeof AudioEncoder === 'undefined') return null;
  const config: AudioEncoderConfig = { codec: 'opus', sampleRate: OPUS_RATE_HZ, numberOfChannels: channels, bitrate: 96_000 };
  const support = await AudioEncoder.isConfigSupported(config).catch(() => null);
  return support?.supported ? config : null;
}

/** True when this browser has the encoders the WebCodecs export needs. */
export async function canEncodeVideo(sizePx: number, fps: number, channels: number): Promise<boolean> {
  return (await videoConfig(sizePx, fps)) !== null && (await audioConfig(Math.min(2, channels))) !== null;
}

/** The OpusHead a WebM Opus track carries when the encoder gives no description of its own. */
function opusHead(channels: number, preSkip: number, inputRateHz: number): Uint8Array<ArrayBuffer> {
  const b = new Uint8Array(19);
  b.set([0x4f, 0x70, 0x75, 0x73, 0x48, 0x65, 0x61, 0x64]); // "OpusHead"
  const v = new DataView(b.buffer);
  v.setUint8(8, 1);
  v.setUint8(9, channels);
  v.setUint16(10, preSkip, true);
  v.setUint32(12, inputRateHz, true);
  v.setInt16(16, 0, true);
  v.setUint8(18, 0);
  return b;
}

/**
 * Encodes the mouth for `timeline` with `audio` as a WebM video of `sizePx` at the timeline's
 * frame rate. `onProgress` gets the fraction done. Throws if the browser lacks the encoders
 * (see `canEncodeVideo`).
 */
export async function encodeVideo(
  audio: AudioBuffer,
  timeline: Timeline,
  sizePx: number,
  onProgress: (fraction: number) => void = () => undefined,
): Promise<Blob> {
  const fps = timeline.fps;
  const channels = Math.min(2, audio.numberOfChannels);
  const video = await videoConfig(sizePx, fps);
  const audioCfg = await audioConfig(channels);
  if (!video || !audioCfg) throw new Error('this browser cannot encode VP8/VP9 and Opus');
  const chunks: WebmChunk[] = [];
  let failure: Error | null = null;
  const fail = (e: DOMException) => {
    failure ??= new Error(`the encoder failed: ${e.message}`);
  };

  // ---- audio: rendered at 48 kHz offline, then encoded in 20 ms blocks ----
  let description: Uint8Array<ArrayBuffer> | null = null;
  const audioEncoder = new AudioEncoder({
    output: (chunk, meta) => {
      const d = meta?.decoderConfig?.description;
      if (d && !description) {
        const view = ArrayBuffer.isView(d) ? new Uint8Array(d.buffer, d.byteOffset, d.byteLength) : new Uint8Array(d);
        description = view.slice();
      }
      chunks.push({ track: 'audio', timestamp_us: chunk.timestamp, key: true, data: bytesOf(chunk) });
    },
    error: fail,
  });
  audioEncoder.configure(audioCfg);
  const frames48 = Math.max(1, Math.ceil(audio.duration * OPUS_RATE_HZ));
  const offline = new OfflineAudioContext(channels, frames48, OPUS_RATE_HZ);
  const src = offline.createBufferSource();
  src.buffer = audio;
  src.connect(offline.destination);
  src.start();
  const rendered = await offline.startRendering();
  const planes = Array.from({ length: channels }, (_, c) => rendered.getChannelData(c));
  for (let first = 0; first < frames48; first += AUDIO_BLOCK) {
    const n = Math.min(AUDIO_BLOCK, frames48 - first);
    const block = new Float32Array(n * channels);
    for (let c = 0; c < channels; c++) block.set(planes[c]!.subarray(first, first + n), c * n);
    const data = new AudioData({
      format: 'f32-planar',
      sampleRate: OPUS_RATE_HZ,
      numberOfFrames: n,
      numberOfChannels: channels,
      timestamp: Math.round((first * 1e6) / OPUS_RATE_HZ),
      data: block,
    });
    audioEncoder.encode(data);
    data.close();
  }
  const audioDone = audioEncoder.flush();

  // ---- video: one picture per timeline frame, timestamps k / fps exactly ----
  const videoEncoder = new VideoEncoder({
    output: (chunk) =>
      chunks.push({ track: 'video', timestamp_us: chunk.timestamp, key: chunk.type === 'key', data: bytesOf(chunk) }),
    error: fail,
  });
  videoEncoder.configure(video.config);
  const canvas = document.createElement('canvas');
  const mouth = await MouthCanvas.create(canvas, sizePx);
  const frameCount = Math.max(1, Math.ceil(audio.duration * fps - 1e-9));
  const pose: MouthParams = { jaw: 0, flare: 0, edges: 0, corners: 0 };
  const frameUs = 1e6 / fps;
  const keyEvery = Math.max(1, Math.round(KEY_EVERY_S * fps));
  for (let k = 0; k < frameCount; k++) {
    if (failure) break;
    mouth.draw(frameParamsInto(timeline, Math.min(k, timeline.t_s.length - 1), pose));
    const frame = new VideoFrame(canvas, { timestamp: Math.round(k * frameUs), duration: Math.round(frameUs) });
    videoEncoder.encode(frame, { keyFrame: k % keyEvery === 0 });
    frame.close();
    // Let the encoder drain and the page breathe: a few frames at a time.
    while (videoEncoder.encodeQueueSize > MAX_QUEUE) await nextTask();
    if (k % 8 === 7) {
      onProgress((k + 1) / frameCount);
      await nextTask();
    }
  }
  await Promise.all([videoEncoder.flush(), audioDone]);
  videoEncoder.close();
  audioEncoder.close();
  if (failure) throw failure;
  onProgress(1);
  // Chromium's Opus encoder starts with a 312-sample look-ahead (pre-skip) unless it says otherwise.
  const preSkip = 312;
  return muxWebm(
    {
      video: { codec: video.codec, width: sizePx, height: sizePx, fps },
      audio: {
        codec: 'A_OPUS',
        sampleRateHz: OPUS_RATE_HZ,
        channels,
        codecPrivate: description ?? opusHead(channels, preSkip, audio.sampleRate),
        codecDelay_ns: Math.round((preSkip * 1e9) / OPUS_RATE_HZ),
      },
      // The file lasts as long as its sound; the last picture (frame N − 1) holds to its end.
      duration_s: audio.duration,
    },
    chunks,
  );
}
