// Small pure helpers the plans share: linear maps from data to CSS pixels, runs of pulses,
// and the pulse sounding at a time.

import type { SurfaceTrack } from '../../shared/protocol.ts';
import { niceTicks, tickLabel, type Axis, type Margins, type Range, type Rect } from '../plot.ts';

/** A linear map from a data interval onto a pixel interval (which may run backwards). */
export interface LinearMap {
  (value: number): number;
  readonly domain: Range;
  invert(px: number): number;
  /** The map is `pxFrom + (value - domain.min) * scale`: for loops that inline it. */
  readonly pxFrom: number;
  readonly scale: number;
}

export function linearMap(domain: Range, pxFrom: number, pxTo: number): LinearMap {
  const span = domain.max - domain.min || 1;
  const scale = (pxTo - pxFrom) / span;
  const map = ((v: number) => pxFrom + (v - domain.min) * scale) as LinearMap;
  Object.defineProperty(map, 'domain', { value: domain });
  Object.defineProperty(map, 'pxFrom', { value: pxFrom });
  Object.defineProperty(map, 'scale', { value: scale });
  map.invert = (px: number) => domain.min + (px - pxFrom) / scale;
  return map;
}

/** The plotting area inside `margins` of a width × height box (at least 1 px each way). */
export function innerArea(width: number, height: number, margins: Margins): Rect {
  return {
    x: margins.left,
    y: margins.top,
    width: Math.max(1, width - margins.left - margins.right),
    height: Math.max(1, height - margins.top - margins.bottom),
  };
}

/** An axis with about `target` nice ticks placed by `toPx`. */
export function axisOf(range: Range, label: string, toPx: (v: number) => number, target = 5): Axis {
  const values = niceTicks(range.min, range.max, target);
  const step = values.length > 1 ? values[1]! - values[0]! : range.max - range.min;
  return { range, label, ticks: values.map((value) => ({ value, px: toPx(value), label: tickLabel(value, step) })) };
}

/** `range` widened by `pad` of its span on each side. */
export function padded(range: Range, pad: number): Range {
  const span = range.max - range.min || 1;
  return { min: range.min - span * pad, max: range.max + span * pad };
}

/**
 * A pulse that starts more than this many of the previous pulse's periods after that
 * pulse's start begins a new voiced run (the moment plane draws one polyline per run).
 */
export const RUN_GAP_PERIODS = 2;

/** True when pulse `i` starts a new voiced run after pulse `i - 1`. */
export function startsRun(t_s: ArrayLike<number>, period_s: ArrayLike<number>, i: number): boolean {
  if (i === 0) return true;
  const gap = t_s[i]! - t_s[i - 1]!;
  return !(gap >= 0 && gap <= RUN_GAP_PERIODS * period_s[i - 1]!);
}

/**
 * The pulse sounding at `time_s`: the last pulse starting at or before it, provided the time
 * is within RUN_GAP_PERIODS of that pulse's periods (otherwise it is a pause: -1).
 * `t_s` must be sorted ascending (pulses are, in time order).
 */
export function pulseAt(t_s: ArrayLike<number>, period_s: ArrayLike<number>, time_s: number): number {
  if (!Number.isFinite(time_s)) return -1;
  let lo = 0;
  let hi = t_s.length; // the answer is lo - 1 where t_s[lo - 1] <= time < t_s[lo]
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if (t_s[mid]! <= time_s) lo = mid + 1;
    else hi = mid;
  }
  const i = lo - 1;
  if (i < 0) return -1;
  return time_s - t_s[i]! <= RUN_GAP_PERIODS * period_s[i]! ? i : -1;
}

/** Position of pulse `i` in `pulses` (sorted ascending), or -1 when it is not there. */
export function indexOfPulse(pulses: Int32Array, i: number): number {
  let lo = 0;
  let hi = pulses.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if (pulses[mid]! < i) lo = mid + 1;
    else hi = mid;
  }
  return lo < pulses.length && pulses[lo] === i ? lo : -1;
}

/** How far the current-pulse marker reaches from its centre, CSS px (paint.ts: a ring of radius 6, a 2 px line). */
export const MARKER_REACH_PX = 7;

/**
 * Whether the current-pulse marker at (x, y) crosses the edge of `area` and so is drawn clipped
 * to it. Most markers lie inside: they are drawn without a clip, which costs the canvas a saved
 * state (some 0.7 KB of the page's garbage-collected heap) each time.
 */
export function markerCrossesEdge(area: Rect, x: number, y: number): boolean {
  const r = MARKER_REACH_PX;
  return x - r < area.x || y - r < area.y || x + r > area.x + area.width || y + r > area.y + area.height;
}

/** A serial number per track object (the views never change a track in place). */
const trackSerials = new WeakMap<object, number>();
let nextTrackSerial = 1;

/**
 * A name for the pixel points a plan makes of `track` with the maps it names (`parts`): the
 * same name, the same points, so a raster of them can be reused without comparing them.
 */
export function trackKey(track: object | null, ...parts: readonly (number | string)[]): string {
  if (!track) return 'none';
  let serial = trackSerials.get(track);
  if (serial === undefined) {
    serial = nextTrackSerial++;
    trackSerials.set(track, serial);
  }
  return `track ${serial} ${parts.join(' ')}`;
}

/** A track in CSS pixels: its finite pulses' points (interleaved x, y), their pulse indices, the runs. */
export interface PlacedTrack {
  points: Float32Array;
  pulse: Int32Array;
  /** Point indices where a voiced run starts (after a gap or a pulse the model could not place). */
  runStarts: number[];
}

/**
 * The finite pulses of `track` mapped to CSS pixels by `toX` (mean) and `toY` (variance),
 * first clamped into the maps' domains when `clamp` (as the surfaces read a track). The maps'
 * arithmetic is inlined: a 10-minute file has 20 000 pulses, placed once, in cold code.
 */
export function placeTrack(track: Pick<SurfaceTrack, 't_s' | 'period_s' | 'xy'> | null, toX: LinearMap, toY: LinearMap, clamp: boolean): PlacedTrack {
  const n = track ? Math.min(track.t_s.length, track.period_s.length, track.xy.length / 2) : 0;
  const points = new Float32Array(2 * n);
  const pulse = new Int32Array(n);
  const runStarts: number[] = [];
  const { min: x0, max: x1 } = toX.domain;
  const { min: y0, max: y1 } = toY.domain;
  let kept = 0;
  let broken = true;
  for (let i = 0; i < n; i++) {
    let m = track!.xy[2 * i]!;
    let v = track!.xy[2 * i + 1]!;
    if (!(Number.isFinite(m) && Number.isFinite(v))) {
      broken = true;
      continue;
    }
    if (broken || startsRun(track!.t_s, track!.period_s, i)) runStarts.push(kept);
    broken = false;
    if (clamp) {
      m = Math.min(x1, Math.max(x0, m));
      v = Math.min(y1, Math.max(y0, v));
    }
    points[2 * kept] = toX.pxFrom + (m - x0) * toX.scale;
    points[2 * kept + 1] = toY.pxFrom + (v - y0) * toY.scale;
    pulse[kept] = i;
    kept++;
  }
  return { points: points.slice(0, 2 * kept), pulse: pulse.slice(0, kept), runStarts };
}
