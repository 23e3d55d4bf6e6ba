// What to draw in the timeline: the waveform's envelope, the segments (silence, voiced,
// unvoiced) as a band, the closures, the four parameter curves and the playhead, plus the
// x ↔ time mapping used for seeking by click. Pure; views/paint.ts draws the plan.

import { PEAK_BLOCK_SAMPLES, peaksInto, SEGMENT_KINDS, type SegmentColumns, type WaveformPeaks } from '../../shared/protocol.ts';
import type { Axis, Margins, Rect } from '../plot.ts';
import { PARAM_COLORS, PARAMS, SEGMENT_COLORS, type ParamName } from './colors.ts';
import { axisOf, innerArea, linearMap, type LinearMap } from './geometry.ts';

export const TIMELINE_MARGINS: Margins = { left: 64, right: 12, top: 8, bottom: 26 };

// The waveform envelope is computed where the samples are (the worker); see shared/protocol.ts.
export { PEAK_BLOCK_SAMPLES, waveformPeaks, type WaveformPeaks } from '../../shared/protocol.ts';

/** Samples waveformPeaksInSlices reads between yields (about 5 ms of work). */
export const PEAK_SLICE_SAMPLES = 1 << 20;

/**
 * waveformPeaks without a long task: the same result, computed a slice at a time with a
 * yield to the event loop between slices, so a 10-minute file does not block the page for
 * the ~100 ms a single pass takes. `yieldNow` is injectable for tests.
 */
export async function waveformPeaksInSlices(
  samples: ArrayLike<number>,
  sampleRateHz: number,
  blockSamples = PEAK_BLOCK_SAMPLES,
  sliceSamples = PEAK_SLICE_SAMPLES,
  yieldNow: () => Promise<void> = () => new Promise((resolve) => setTimeout(resolve, 0)),
): Promise<WaveformPeaks> {
  const size = Math.max(1, Math.floor(blockSamples));
  const blocks = Math.ceil(samples.length / size);
  const peaks = { blockS: sampleRateHz > 0 ? size / sampleRateHz : 0, min: new Float32Array(blocks), max: new Float32Array(blocks) };
  const blocksPerSlice = Math.max(1, Math.floor(sliceSamples / size));
  for (let first = 0; first < blocks; first += blocksPerSlice) {
    if (first > 0) await yieldNow();
    peaksInto(samples, size, first, Math.min(blocks, first + blocksPerSlice), peaks);
  }
  return peaks;
}

/** Parameter curves over time: one time column, one value column per parameter. */
export interface CurveColumns {
  t_s: ArrayLike<number>;
  jaw: ArrayLike<number>;
  flare: ArrayLike<number>;
  edges: ArrayLike<number>;
  corners: ArrayLike<number>;
}

export interface TimelineInput {
  duration_s: number;
  peaks: WaveformPeaks | null;
  segments: SegmentColumns | null;
  closures: { start_s: ArrayLike<number>; end_s: ArrayLike<number> } | null;
  curves: CurveColumns | null;
  /** Playhead time, or null to hide it. */
  playhead_s: number | null;
}

/** The part of the plan that maps x to time and back (what a click handler needs). */
export interface TimeAxisLayout {
  /** Left edge and width of the plotting area, CSS pixels. */
  x: number;
  width: number;
  start_s: number;
  end_s: number;
}

export interface TimelinePlan {
  width: number;
  height: number;
  area: Rect;
  time: TimeAxisLayout;
  xAxis: Axis;
  waveform: {
    rect: Rect;
    /** Per pixel column: x, yTop, yBottom (CSS pixels); an empty column is left out. */
    columns: Float32Array;
  };
  segmentBand: Rect;
  segments: { x: number; width: number; kind: (typeof SEGMENT_KINDS)[number]; color: string }[];
  curvesRect: Rect;
  /** y of the value 0 in the curves lane. */
  zeroY: number;
  closures: { x: number; width: number }[];
  curves: { name: ParamName; color: string; points: Float32Array; lineWidth: number }[];
  playheadX: number | null;
}

/** Time at CSS x (clamped to the shown range): for seeking by click. */
export function timelineXToTime(layout: TimeAxisLayout, x: number): number {
  if (!(layout.width > 0) || !(layout.end_s > layout.start_s)) return layout.start_s;
  const f = Math.min(1, Math.max(0, (x - layout.x) / layout.width));
  return layout.start_s + f * (layout.end_s - layout.start_s);
}

/** CSS x of time `t_s` (not clamped). */
export function timelineTimeToX(layout: TimeAxisLayout, t_s: number): number {
  const span = layout.end_s - layout.start_s;
  return layout.x + (span > 0 ? ((t_s - layout.start_s) / span) * layout.width : 0);
}

/** x of the playhead at `t_s` (clamped to the shown range), or null to hide it. */
export function timelinePlayheadX(layout: TimeAxisLayout, t_s: number | null): number | null {
  if (t_s === null || !Number.isFinite(t_s)) return null;
  return timelineTimeToX(layout, Math.min(layout.end_s, Math.max(layout.start_s, t_s)));
}

/**
 * Min–max decimation of one curve to at most two points per pixel column (the first
 * extreme first), so a long timeline keeps every peak without drawing every frame. A
 * LinearMap for x is inlined (a 10-minute timeline is 36 000 frames a curve, run once, cold).
 */
export function decimateCurve(
  t_s: ArrayLike<number>,
  values: ArrayLike<number>,
  toX: ((t: number) => number) | LinearMap,
  toY: (v: number) => number,
): Float32Array {
  const n = Math.min(t_s.length, values.length);
  const linear = 'scale' in toX ? toX : null;
  const xFrom = linear ? linear.pxFrom : 0;
  const xMin = linear ? linear.domain.min : 0;
  const xScale = linear ? linear.scale : 1;
  // Each column's one or two extremes (x, value), made points once all are known.
  // Room for every column of a LinearMap's range (grown if values fall outside it).
  const columns = linear ? Math.ceil(Math.abs(xScale * (linear.domain.max - xMin))) + 2 : 1024;
  let out = new Float64Array(4 * Math.min(n, columns));
  let len = 0;
  let col = NaN;
  let lo = 0;
  let hi = 0;
  let loAt = 0;
  let hiAt = 0;
  for (let i = 0; i <= n; i++) {
    let v = 0;
    let c = NaN;
    if (i < n) {
      v = values[i]!;
      if (!Number.isFinite(v)) continue;
      const t = t_s[i]!;
      c = Math.floor(linear ? xFrom + (t - xMin) * xScale : toX(t));
      if (c === col) {
        if (v < lo) {
          lo = v;
          loAt = i;
        }
        if (v > hi) {
          hi = v;
          hiAt = i;
        }
        continue;
      }
    }
    if (!Number.isNaN(col)) {
      if (len + 4 > out.length) {
        const grown = new Float64Array(2 * out.length + 4);
        grown.set(out.subarray(0, len));
        out = grown;
      }
      const first = loAt <= hiAt ? lo : hi;
      const second = loAt <= hiAt ? hi : lo;
      out[len++] = col + 0.5;
      out[len++] = first;
      if (second !== first) {
        out[len++] = col + 0.5;
        out[len++] = second;
      }
    }
    col = c;
    lo = hi = v;
    loAt = hiAt = i;
  }
  const points = new Float32Array(len);
  for (let k = 0; k < len; k += 2) {
    points[k] = out[k]!;
    points[k + 1] = toY(out[k + 1]!);
  }
  return points;
}

/** Stroke width of a curve, CSS pixels; a curve denser than one point per pixel column is a hairline. */
export const CURVE_LINE_PX = 1.5;

/**
 * Width to stroke a curve of `points` (interleaved x, y) across `columns` pixel columns: a
 * decimated curve (more points than columns) zigzags between each column's extremes, which
 * reads as a band either way, and a wide stroke of such a path costs the rasteriser hundreds
 * of milliseconds (its joins overlap); a one-pixel hairline costs a few.
 */
export function curveLineWidth(points: Float32Array, columns: number): number {
  return points.length / 2 > columns ? 1 : CURVE_LINE_PX;
}

export function timelinePlan(input: TimelineInput, width: number, height: number, margins = TIMELINE_MARGINS): TimelinePlan {
  const area = innerArea(width, height, margins);
  const end = Number.isFinite(input.duration_s) && input.duration_s > 0 ? input.duration_s : 1;
  const time: TimeAxisLayout = { x: area.x, width: area.width, start_s: 0, end_s: end };
  const toX = linearMap({ min: 0, max: end }, area.x, area.x + area.width);

  // Lanes: waveform 38 %, a 10 px segment band, curves below.
  const band = 10;
  const waveH = Math.max(1, Math.round((area.height - band - 6) * 0.38));
  const waveRect: Rect = { x: area.x, y: area.y, width: area.width, height: waveH };
  const segmentBand: Rect = { x: area.x, y: area.y + waveH + 3, width: area.width, height: band };
  const curvesTop = segmentBand.y + band + 3;
  const curvesRect: Rect = { x: area.x, y: curvesTop, width: area.width, height: Math.max(1, area.y + area.height - curvesTop) };

  // Waveform envelope, symmetric scale on the peak magnitude.
  const cols: number[] = [];
  const peaks = input.peaks;
  if (peaks && peaks.blockS > 0 && peaks.min.length > 0) {
    let peak = 1e-9;
    for (let b = 0; b < peaks.min.length; b++) peak = Math.max(peak, Math.abs(peaks.min[b]!), Math.abs(peaks.max[b]!));
    const mid = waveRect.y + waveRect.height / 2;
    const half = waveRect.height / 2;
    const blocks = peaks.min.length;
    for (let c = 0; c < Math.floor(area.width); c++) {
      const t0 = (c / area.width) * end;
      const t1 = ((c + 1) / area.width) * end;
      const b0 = Math.floor(t0 / peaks.blockS);
      const b1 = Math.max(b0 + 1, Math.ceil(t1 / peaks.blockS));
      if (b0 >= blocks) break;
      let lo = Infinity;
      let hi = -Infinity;
      for (let b = b0; b < Math.min(b1, blocks); b++) {
        lo = Math.min(lo, peaks.min[b]!);
        hi = Math.max(hi, peaks.max[b]!);
      }
      // At least one pixel tall, so silence reads as a line rather than nothing.
      const yTop = mid - (hi / peak) * half;
      const yBottom = Math.max(yTop + 1, mid - (lo / peak) * half);
      cols.push(area.x + c + 0.5, yTop, yBottom);
    }
  }

  const segments: TimelinePlan['segments'] = [];
  const seg = input.segments;
  if (seg) {
    const n = Math.min(seg.start_s.length, seg.end_s.length, seg.kind.length);
    for (let i = 0; i < n; i++) {
      const kind = SEGMENT_KINDS[seg.kind[i]!];
      if (kind === undefined) continue;
      const x0 = toX(seg.start_s[i]!);
      const x1 = toX(seg.end_s[i]!);
      if (!(x1 > x0)) continue;
      segments.push({ x: x0, width: x1 - x0, kind, color: SEGMENT_COLORS[kind] });
    }
  }

  const closures: TimelinePlan['closures'] = [];
  const cl = input.closures;
  if (cl) {
    for (let i = 0; i < Math.min(cl.start_s.length, cl.end_s.length); i++) {
      const x0 = toX(cl.start_s[i]!);
      const x1 = toX(cl.end_s[i]!);
      if (x1 > x0) closures.push({ x: x0, width: Math.max(1, x1 - x0) });
    }
  }

  const toV = linearMap({ min: -1, max: 1 }, curvesRect.y + curvesRect.height - 2, curvesRect.y + 2);
  const curves: TimelinePlan['curves'] = [];
  if (input.curves) {
    for (const name of PARAMS) {
      const points = decimateCurve(input.curves.t_s, input.curves[name], toX, toV);
      curves.push({ name, color: PARAM_COLORS[name], points, lineWidth: curveLineWidth(points, area.width) });
    }
  }

  return {
    width,
    height,
    area,
    time,
    xAxis: axisOf({ min: 0, max: end }, 'time (s)', toX, Math.max(2, Math.round(area.width / 90))),
    waveform: { rect: waveRect, columns: Float32Array.from(cols) },
    segmentBand,
    segments,
    curvesRect,
    zeroY: toV(0),
    closures,
    curves,
    playheadX: timelinePlayheadX(time, input.playhead_s),
  };
}
