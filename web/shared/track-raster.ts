// A long file's track as pixels: its lines and dots written straight into an RGBA buffer at
// the canvas' device resolution. Tens of thousands of anti-aliased paths would block the page
// for hundreds of milliseconds. Pure: points in, pixels out. The raster worker
// (web/worker/raster.worker.ts) runs it off the page's thread (cold, for 20 000 pulses, it
// took 25-45 ms there), and views/paint.ts draws the pixels it returns.

/** [r, g, b, a], each 0‥255. */
export type Rgba = readonly [number, number, number, number];

/** The CSS-to-device transform of the canvas (scale and offset; no rotation or skew). */
export interface DeviceTransform {
  a: number;
  d: number;
  e: number;
  f: number;
}

export interface TrackRasterInput {
  /** Track points in CSS pixels, interleaved x, y. */
  points: Float32Array;
  /** Point indices where a new run starts (not joined to the point before). */
  runStarts: readonly number[];
  transform: DeviceTransform;
  /** Size of the buffer, device pixels. */
  width: number;
  height: number;
  line: Rgba;
  dot: Rgba;
  /** Dot radius, CSS pixels. */
  radius: number;
}

/** Most pixel steps drawn for one line (a wild point does not cost millions of writes). */
export const MAX_LINE_STEPS = 4096;

/** Packs a colour as the 32-bit word an RGBA8 buffer holds on a little-endian machine. */
function packed(c: Rgba): number {
  return ((c[3] & 255) << 24) | ((c[2] & 255) << 16) | ((c[1] & 255) << 8) | (c[0] & 255);
}

/**
 * RGBA8 pixels (straight alpha, row-major, `width` × `height`) of the track: each pair of
 * consecutive points in a run joined by a one-pixel line (a pixel per step along the longer
 * axis, at floor of the interpolated position), then a filled disc of `radius` (at least one
 * device pixel) on every point, dots over lines. Pixels off the buffer and non-finite points
 * are skipped. Untouched pixels are transparent.
 */
export function rasterizeTrack(input: TrackRasterInput): Uint8ClampedArray<ArrayBuffer> {
  const width = Math.max(1, Math.floor(input.width));
  const height = Math.max(1, Math.floor(input.height));
  const out = new Uint8ClampedArray(4 * width * height);
  // The buffer as 32-bit words, one per pixel (RGBA bytes in order on little-endian machines).
  const words = new Uint32Array(out.buffer);
  const little = new Uint8Array(Uint16Array.of(1).buffer)[0] === 1;
  const toWord = (c: Rgba) =>
    little ? packed(c) >>> 0 : (((c[0] & 255) << 24) | ((c[1] & 255) << 16) | ((c[2] & 255) << 8) | (c[3] & 255)) >>> 0;
  const lineWord = toWord(input.line);
  const dotWord = toWord(input.dot);
  const { a, d, e, f } = input.transform;
  const pts = input.points;
  const n = pts.length >> 1;
  const breaks = new Uint8Array(n + 1);
  for (const s of input.runStarts) if (s >= 0 && s <= n) breaks[s] = 1;

  for (let i = 1; i < n; i++) {
    if (breaks[i]) continue;
    const x0 = a * pts[2 * i - 2]! + e;
    const y0 = d * pts[2 * i - 1]! + f;
    const x1 = a * pts[2 * i]! + e;
    const y1 = d * pts[2 * i + 1]! + f;
    if (!(Number.isFinite(x0) && Number.isFinite(y0) && Number.isFinite(x1) && Number.isFinite(y1))) continue;
    const steps = Math.min(MAX_LINE_STEPS, Math.ceil(Math.max(Math.abs(x1 - x0), Math.abs(y1 - y0))));
    const dx = x1 - x0;
    const dy = y1 - y0;
    for (let s = 0; s <= steps; s++) {
      const t = steps === 0 ? 0 : s / steps;
      const x = Math.floor(x0 + dx * t);
      const y = Math.floor(y0 + dy * t);
      if (x >= 0 && y >= 0 && x < width && y < height) words[y * width + x] = lineWord;
    }
  }

  // The disc's pixels as offsets from its centre pixel, in the order the definition visits them.
  const r = Math.max(1, input.radius * a);
  const reach = Math.ceil(r);
  const discX: number[] = [];
  const discY: number[] = [];
  for (let oy = -reach; oy <= reach; oy++) {
    for (let ox = -reach; ox <= reach; ox++) {
      if (ox * ox + oy * oy <= r * r) {
        discX.push(ox);
        discY.push(oy);
      }
    }
  }
  const discOffset = Int32Array.from(discX, (ox, k) => discY[k]! * width + ox);
  const discLength = discOffset.length;
  for (let i = 0; i < n; i++) {
    const cx = a * pts[2 * i]! + e;
    const cy = d * pts[2 * i + 1]! + f;
    if (!(Number.isFinite(cx) && Number.isFinite(cy))) continue;
    const fx = Math.floor(cx);
    const fy = Math.floor(cy);
    if (fx >= reach && fy >= reach && fx + reach < width && fy + reach < height) {
      const centre = fy * width + fx;
      for (let k = 0; k < discLength; k++) words[centre + discOffset[k]!] = dotWord;
      continue;
    }
    for (let k = 0; k < discLength; k++) {
      const x = fx + discX[k]!;
      const y = fy + discY[k]!;
      if (x >= 0 && y >= 0 && x < width && y < height) words[y * width + x] = dotWord;
    }
  }
  return out;
}

/** [r, g, b, a 0‥255] of a CSS `rgb()`/`rgba()` or `#rrggbb` colour (opaque black otherwise). */
export function rgbaOf(css: string): [number, number, number, number] {
  const hex = /^#([0-9a-f]{6})$/i.exec(css);
  if (hex) {
    const v = parseInt(hex[1]!, 16);
    return [(v >> 16) & 255, (v >> 8) & 255, v & 255, 255];
  }
  const m = /rgba?\(\s*([\d.]+)\s*,\s*([\d.]+)\s*,\s*([\d.]+)\s*(?:,\s*([\d.]+)\s*)?\)/.exec(css);
  if (!m) return [0, 0, 0, 255];
  return [Number(m[1]), Number(m[2]), Number(m[3]), Math.round(255 * (m[4] === undefined ? 1 : Number(m[4])))];
}

/** To the raster worker: rasterise `input`. */
export interface TrackRasterRequest {
  id: number;
  input: TrackRasterInput;
}

/** From the raster worker: the pixels of request `id` (`width` × `height` RGBA8). */
export interface TrackRasterReply {
  id: number;
  pixels: Uint8ClampedArray<ArrayBuffer>;
  width: number;
  height: number;
}
