// A small WebM (Matroska) writer for one video and one audio track: enough for the encoded
// chunks of WebCodecs (VP8/VP9 and Opus) to become a file every player opens, with its
// duration stated in the header. The whole file is built in memory (a mouth video is small).
//
// EBML in brief: every element is an ID (1–4 bytes, its own length marker included), a size
// as a variable-length integer (the count of leading zero bits says how many bytes follow),
// and the payload. Times are in milliseconds (TimecodeScale 1 000 000 ns); a SimpleBlock's
// time is a signed 16-bit offset from its Cluster's time.

const ID = {
  EBML: 0x1a45dfa3,
  EBMLVersion: 0x4286,
  EBMLReadVersion: 0x42f7,
  EBMLMaxIDLength: 0x42f2,
  EBMLMaxSizeLength: 0x42f3,
  DocType: 0x4282,
  DocTypeVersion: 0x4287,
  DocTypeReadVersion: 0x4285,
  Segment: 0x18538067,
  Info: 0x1549a966,
  TimecodeScale: 0x2ad7b1,
  MuxingApp: 0x4d80,
  WritingApp: 0x5741,
  Duration: 0x4489,
  Tracks: 0x1654ae6b,
  TrackEntry: 0xae,
  TrackNumber: 0xd7,
  TrackUID: 0x73c5,
  TrackType: 0x83,
  FlagLacing: 0x9c,
  CodecID: 0x86,
  CodecPrivate: 0x63a2,
  CodecDelay: 0x56aa,
  SeekPreRoll: 0x56bb,
  DefaultDuration: 0x23e383,
  Video: 0xe0,
  PixelWidth: 0xb0,
  PixelHeight: 0xba,
  Audio: 0xe1,
  SamplingFrequency: 0xb5,
  Channels: 0x9f,
  Cluster: 0x1f43b675,
  Timecode: 0xe7,
  SimpleBlock: 0xa3,
} as const;

type Bytes = Uint8Array<ArrayBuffer>;

function concat(parts: readonly Bytes[]): Bytes {
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

/** An element ID: its bytes as written (the length marker is part of the ID). */
function idBytes(id: number): Bytes {
  const out: number[] = [];
  for (let v = id; v > 0; v = Math.floor(v / 256)) out.unshift(v & 0xff);
  return Uint8Array.from(out);
}

/** A size as an EBML variable-length integer, in the fewest bytes (all-ones values are reserved). */
export function vint(n: number): Bytes {
  for (let length = 1; length <= 8; length++) {
    if (n < 2 ** (7 * length) - 1) {
      const out = new Uint8Array(length);
      let v = n;
      for (let i = length - 1; i >= 0; i--) {
        out[i] = v % 256;
        v = Math.floor(v / 256);
      }
      out[0]! |= 1 << (8 - length);
      return out;
    }
  }
  throw new Error(`EBML size ${n} is too large`);
}

function element(id: number, payload: Bytes): Bytes {
  return concat([idBytes(id), vint(payload.length), payload]);
}

function uint(id: number, value: number): Bytes {
  const out: number[] = [];
  let v = Math.max(0, Math.floor(value));
  do {
    out.unshift(v % 256);
    v = Math.floor(v / 256);
  } while (v > 0);
  return element(id, Uint8Array.from(out));
}

function float(id: number, value: number): Bytes {
  const b = new Uint8Array(8);
  new DataView(b.buffer).setFloat64(0, value);
  return element(id, b);
}

function text(id: number, value: string): Bytes {
  return element(id, Uint8Array.from(value, (c) => c.charCodeAt(0) & 0x7f));
}

function master(id: number, children: readonly Bytes[]): Bytes {
  return element(id, concat(children));
}

/** One encoded frame of a track, with its presentation time. */
export interface WebmChunk {
  track: 'video' | 'audio';
  timestamp_us: number;
  key: boolean;
  data: Bytes;
}

export interface WebmTracks {
  video: { codec: 'V_VP8' | 'V_VP9'; width: number; height: number; fps: number };
  audio: { codec: 'A_OPUS'; sampleRateHz: number; channels: number; codecPrivate: Bytes | null; codecDelay_ns: number };
  /** The file's duration, seconds (written in Info, as a player reads it). */
  duration_s: number;
}

/** Longest span of one Cluster, ms: well within a SimpleBlock's signed 16-bit offset. */
const CLUSTER_MS = 2000;

/** The WebM file holding `chunks` (any order; they are sorted by time, video first on ties). */
export function muxWebm(tracks: WebmTracks, chunks: readonly WebmChunk[]): Blob {
  const header = master(ID.EBML, [
    uint(ID.EBMLVersion, 1),
    uint(ID.EBMLReadVersion, 1),
    uint(ID.EBMLMaxIDLength, 4),
    uint(ID.EBMLMaxSizeLength, 8),
    text(ID.DocType, 'webm'),
    uint(ID.DocTypeVersion, 4),
    uint(ID.DocTypeReadVersion, 2),
  ]);
  const info = master(ID.Info, [
    uint(ID.TimecodeScale, 1_000_000),
    text(ID.MuxingApp, 'lipsurf'),
    text(ID.WritingApp, 'lipsurf'),
    float(ID.Duration, tracks.duration_s * 1000),
  ]);
  const v = tracks.video;
  const a = tracks.audio;
  const trackList = master(ID.Tracks, [
    master(ID.TrackEntry, [
      uint(ID.TrackNumber, 1),
      uint(ID.TrackUID, 1),
      uint(ID.TrackType, 1),
      uint(ID.FlagLacing, 0),
      text(ID.CodecID, v.codec),
      uint(ID.DefaultDuration, Math.round(1e9 / v.fps)),
      master(ID.Video, [uint(ID.PixelWidth, v.width), uint(ID.PixelHeight, v.height)]),
    ]),
    master(ID.TrackEntry, [
      uint(ID.TrackNumber, 2),
      uint(ID.TrackUID, 2),
      uint(ID.TrackType, 2),
      uint(ID.FlagLacing, 0),
      text(ID.CodecID, a.codec),
      ...(a.codecPrivate ? [element(ID.CodecPrivate, a.codecPrivate)] : []),
      uint(ID.CodecDelay, a.codecDelay_ns),
      uint(ID.SeekPreRoll, 80_000_000),
      master(ID.Audio, [float(ID.SamplingFrequency, a.sampleRateHz), uint(ID.Channels, a.channels)]),
    ]),
  ]);
  const sorted = [...chunks].sort(
    (x, y) => x.timestamp_us - y.timestamp_us || (x.track === y.track ? 0 : x.track === 'video' ? -1 : 1),
  );
  const clusters: Bytes[] = [];
  let blocks: Bytes[] = [];
  let clusterMs = -Infinity;
  const flush = () => {
    if (blocks.length) clusters.push(master(ID.Cluster, [uint(ID.Timecode, clusterMs), ...blocks]));
    blocks = [];
  };
  for (const c of sorted) {
    const ms = Math.max(0, Math.round(c.timestamp_us / 1000));
    // A new Cluster at a video key frame once the current one is long enough, or when the offset would overflow.
    if (ms - clusterMs >= CLUSTER_MS * 4 || (c.track === 'video' && c.key && ms - clusterMs >= CLUSTER_MS)) {
      flush();
      clusterMs = ms;
    }
    const head = new Uint8Array(4);
    head[0] = c.track === 'video' ? 0x81 : 0x82; // track number as a 1-byte vint
    new DataView(head.buffer).setInt16(1, ms - clusterMs);
    head[3] = c.key ? 0x80 : 0x00;
    blocks.push(element(ID.SimpleBlock, concat([head, c.data])));
  }
  flush();
  const segment = master(ID.Segment, [info, trackList, ...clusters]);
  return new Blob([header, segment], { type: 'video/webm' });
}
