// What to draw in the moment plane (the paper's Figures 1, 3 and 5 in one view): the
// model's training clusters coloured per sound with their labels, the Delaunay
// triangulation of the predictor surfaces, the moment space R, a file's track as the model
// reads it, the pulse sounding now, and what the pointer is over. Pure: data in, pixels and
// colours out; views/paint.ts draws the plan.
//
// Axes: spectral mean (kHz) to the right, spectral variance (kHz²) upwards, as in the paper.

import type { ModelViewColumns, SurfaceTrack } from '../../shared/protocol.ts';
import type { Axis, Margins, Range, Rect } from '../plot.ts';
import { soundColor, SOUND_WORDS, PARAMS } from './colors.ts';
import { axisOf, indexOfPulse, innerArea, linearMap, markerCrossesEdge, padded, placeTrack, pulseAt, trackKey } from './geometry.ts';

export const MOMENT_MARGINS: Margins = { left: 52, right: 16, top: 14, bottom: 40 };

export interface ClusterPlan {
  id: string;
  /** "aa calm". */
  label: string;
  color: string;
  /** The cluster's points in CSS pixels, interleaved x, y. */
  points: Float32Array;
  /** Centre of the cluster in CSS pixels; the label is drawn beside it. */
  center: { x: number; y: number };
  /** Radii of the ±1σ ellipse in CSS pixels. */
  spread: { rx: number; ry: number };
  /** Where the label's left end sits on its baseline (moved off other labels). */
  labelAt: { x: number; y: number };
}

/** Estimated size of a cluster label in CSS pixels (bold 12 px system font). */
export const LABEL_CHAR_PX = 7.2;
export const LABEL_HEIGHT_PX = 13;

/**
 * Places each label just above-right of its cluster centre, moving it up or down by a line
 * at a time (nearest free place first) until it overlaps no label placed before it.
 * Clusters are placed in order of their centres' height, so the result does not depend on
 * the document order.
 */
export function placeLabels(clusters: { label: string; center: { x: number; y: number } }[]): { x: number; y: number }[] {
  const placed: { x0: number; x1: number; y0: number; y1: number }[] = [];
  const out: { x: number; y: number }[] = clusters.map(() => ({ x: 0, y: 0 }));
  const order = clusters.map((_, i) => i).sort((a, b) => clusters[a]!.center.y - clusters[b]!.center.y || a - b);
  for (const i of order) {
    const c = clusters[i]!;
    const x0 = c.center.x + 5;
    const x1 = x0 + c.label.length * LABEL_CHAR_PX;
    const base = c.center.y - 4;
    let y = base;
    for (let k = 0; k < 40; k++) {
      // 0, -1, +1, -2, +2 … lines away from the natural place.
      const step = k === 0 ? 0 : (k % 2 === 1 ? -1 : 1) * Math.ceil(k / 2);
      y = base + step * LABEL_HEIGHT_PX;
      const y0 = y - LABEL_HEIGHT_PX;
      if (!placed.some((b) => x0 < b.x1 && b.x0 < x1 && y0 < b.y1 && b.y0 < y)) break;
    }
    placed.push({ x0, x1, y0: y - LABEL_HEIGHT_PX, y1: y });
    out[i] = { x: x0, y };
  }
  return out;
}

export interface TrackPlan {
  /** Track points in CSS pixels (finite ones only), interleaved x, y, in time order. */
  points: Float32Array;
  /** Pulse index of each point. */
  pulse: Int32Array;
  /** Point indices where a new voiced run starts (one polyline each). */
  runStarts: number[];
  /** Names these points (geometry.ts trackKey): the same key, the same points. */
  key: string;
}

export interface HoverInfo {
  kind: 'pulse' | 'sound';
  /** Where the hit point is, in CSS pixels. */
  x: number;
  y: number;
  /** Lines of the tooltip. */
  lines: string[];
  /** The pulse (kind 'pulse') or sound (kind 'sound') index. */
  index: number;
  /** Time of the pulse; NaN for a sound. */
  t_s: number;
  mean_khz: number;
  variance_khz2: number;
  /** jaw, flare, edges, corners at the point. */
  values: [number, number, number, number];
}

export interface MomentPlanePlan {
  width: number;
  height: number;
  area: Rect;
  x: Axis;
  y: Axis;
  /** The moment space R in CSS pixels; null without a model. */
  rect: Rect | null;
  /** Triangulation edges, each once: x0, y0, x1, y1. */
  edges: Float32Array;
  clusters: ClusterPlan[];
  track: TrackPlan;
  /** The pulse sounding at the current time, or null (a pause, or no track); `clip`: its marker crosses the area's edge. */
  current: { x: number; y: number; pulse: number; clip: boolean } | null;
  hover: HoverInfo | null;
}

export interface MomentPlaneInput {
  model: ModelViewColumns | null;
  track: SurfaceTrack | null;
  /** Playback time, or null when not playing/seeked. */
  current_s: number | null;
  /** Pointer position in CSS pixels, or null. */
  pointer: { x: number; y: number } | null;
}

/** Radius (CSS pixels) within which the pointer picks a point. */
export const HOVER_RADIUS_PX = 8;

/** The plane shown without a model: about the built-in model's R. */
const FALLBACK: { x: Range; y: Range } = { x: { min: 0.8, max: 1.9 }, y: { min: 0.1, max: 0.8 } };

/** Unique undirected edges of a triangle list (index triples), as pairs [a0, b0, a1, b1, …]. */
export function uniqueEdges(triangles: ArrayLike<number>): Uint32Array {
  const seen = new Set<number>();
  const out: number[] = [];
  for (let t = 0; t + 2 < triangles.length; t += 3) {
    for (let k = 0; k < 3; k++) {
      const a = triangles[t + k]!;
      const b = triangles[t + ((k + 1) % 3)]!;
      const lo = Math.min(a, b);
      const hi = Math.max(a, b);
      const key = lo * 0x1_0000_0000 + hi;
      if (!seen.has(key)) {
        seen.add(key);
        out.push(lo, hi);
      }
    }
  }
  return Uint32Array.from(out);
}

function fmt(v: number, digits: number): string {
  return Number.isFinite(v) ? v.toFixed(digits) : '–';
}

function valueLines(values: readonly number[]): string {
  return PARAMS.map((p, i) => `${p} ${fmt(values[i] ?? NaN, 2)}`).join('  ');
}

export function momentPlanePlan(
  input: MomentPlaneInput,
  width: number,
  height: number,
  margins: Margins = MOMENT_MARGINS,
): MomentPlanePlan {
  const { model, track } = input;
  const area = innerArea(width, height, margins);
  const R = model?.rect;
  const hasRect = R !== undefined && R.length === 4 && R[1]! > R[0]! && R[3]! > R[2]!;
  const xRange = hasRect ? padded({ min: R[0]!, max: R[1]! }, 0.04) : FALLBACK.x;
  const yRange = hasRect ? padded({ min: R[2]!, max: R[3]! }, 0.04) : FALLBACK.y;
  const toX = linearMap(xRange, area.x, area.x + area.width);
  const toY = linearMap(yRange, area.y + area.height, area.y);

  const rect: Rect | null = hasRect
    ? { x: toX(R[0]!), y: toY(R[3]!), width: toX(R[1]!) - toX(R[0]!), height: toY(R[2]!) - toY(R[3]!) }
    : null;

  // Triangulation edges.
  let edges = new Float32Array(0);
  if (model) {
    const pairs = uniqueEdges(model.triangles);
    const nv = model.vertices.length / 2;
    const kept: number[] = [];
    for (let e = 0; e < pairs.length; e += 2) {
      const a = pairs[e]!;
      const b = pairs[e + 1]!;
      if (a >= nv || b >= nv) continue;
      kept.push(toX(model.vertices[2 * a]!), toY(model.vertices[2 * a + 1]!));
      kept.push(toX(model.vertices[2 * b]!), toY(model.vertices[2 * b + 1]!));
    }
    edges = Float32Array.from(kept);
  }

  // Clusters, one per sound.
  const clusters: ClusterPlan[] = [];
  if (model) {
    model.soundIds.forEach((id, s) => {
      const pts: number[] = [];
      for (let i = 0; i < model.clusterPointSounds.length; i++) {
        if (model.clusterPointSounds[i] !== s) continue;
        pts.push(toX(model.clusterPoints[2 * i]!), toY(model.clusterPoints[2 * i + 1]!));
      }
      const cm = model.soundCenters[2 * s] ?? NaN;
      const cv = model.soundCenters[2 * s + 1] ?? NaN;
      const word = SOUND_WORDS[id];
      clusters.push({
        id,
        label: word ? `${id} ${word}` : id,
        color: soundColor(id),
        points: Float32Array.from(pts),
        center: { x: toX(cm), y: toY(cv) },
        spread: {
          rx: Math.abs(toX(cm + (model.soundSpreads[2 * s] ?? 0)) - toX(cm)),
          ry: Math.abs(toY(cv + (model.soundSpreads[2 * s + 1] ?? 0)) - toY(cv)),
        },
        labelAt: { x: 0, y: 0 },
      });
    });
    placeLabels(clusters).forEach((at, i) => (clusters[i]!.labelAt = at));
  }

  // The track, one polyline per voiced run.
  const placed = placeTrack(track, toX, toY, false);
  const trackPlan: TrackPlan = {
    ...placed,
    key: trackKey(track, 'plane', xRange.min, xRange.max, yRange.min, yRange.max, area.x, area.y, area.width, area.height),
  };

  const plan: MomentPlanePlan = {
    width,
    height,
    area,
    x: axisOf(xRange, 'spectral mean (kHz)', toX),
    y: axisOf(yRange, 'spectral variance (kHz²)', toY),
    rect,
    edges,
    clusters,
    track: trackPlan,
    current: null,
    hover: null,
  };
  return { ...plan, ...momentPlaneOverlay(plan, input) };
}

/**
 * The parts of a plan that follow the clock and the pointer, from a plan made for the same
 * data: cheap enough for every animation frame (a binary search and, with a pointer, one
 * pass over the track's points).
 */
export function momentPlaneOverlay(
  plan: MomentPlanePlan,
  input: MomentPlaneInput,
): Pick<MomentPlanePlan, 'current' | 'hover'> {
  const { track } = input;
  let current: MomentPlanePlan['current'] = null;
  if (track && input.current_s !== null) {
    const i = pulseAt(track.t_s, track.period_s, input.current_s);
    const k = i >= 0 ? indexOfPulse(plan.track.pulse, i) : -1;
    if (k >= 0) {
      const x = plan.track.points[2 * k]!;
      const y = plan.track.points[2 * k + 1]!;
      current = { x, y, pulse: i, clip: markerCrossesEdge(plan.area, x, y) };
    }
  }
  const hover = input.pointer ? hitTest(plan, input, input.pointer.x, input.pointer.y) : null;
  return { current, hover };
}

/**
 * What is under the pointer: the nearest track pulse within HOVER_RADIUS_PX (its time,
 * moments and surface values), else the nearest cluster centre (its sound and table
 * values), else null. Outside the plotting area nothing is hit.
 */
export function hitTest(
  plan: MomentPlanePlan,
  input: Pick<MomentPlaneInput, 'model' | 'track'>,
  x: number,
  y: number,
): HoverInfo | null {
  const a = plan.area;
  if (!(x >= a.x && x <= a.x + a.width && y >= a.y && y <= a.y + a.height)) return null;
  const r2 = HOVER_RADIUS_PX * HOVER_RADIUS_PX;
  let best = -1;
  let bestD2 = r2;
  const p = plan.track.points;
  for (let k = 0; k < p.length / 2; k++) {
    const d2 = (p[2 * k]! - x) ** 2 + (p[2 * k + 1]! - y) ** 2;
    if (d2 <= bestD2) {
      bestD2 = d2;
      best = k;
    }
  }
  const track = input.track;
  if (best >= 0 && track) {
    const i = plan.track.pulse[best]!;
    const values: HoverInfo['values'] = [0, 1, 2, 3].map((j) => track.values[4 * i + j] ?? NaN) as HoverInfo['values'];
    const t = track.t_s[i]!;
    const m = track.xy[2 * i]!;
    const v = track.xy[2 * i + 1]!;
    return {
      kind: 'pulse',
      x: p[2 * best]!,
      y: p[2 * best + 1]!,
      index: i,
      t_s: t,
      mean_khz: m,
      variance_khz2: v,
      values,
      lines: [`pulse ${i + 1} at ${fmt(t, 3)} s`, `mean ${fmt(m, 3)} kHz, variance ${fmt(v, 3)} kHz²`, valueLines(values)],
    };
  }
  const model = input.model;
  if (!model) return null;
  let sound = -1;
  bestD2 = r2;
  plan.clusters.forEach((c, s) => {
    const d2 = (c.center.x - x) ** 2 + (c.center.y - y) ** 2;
    if (d2 <= bestD2) {
      bestD2 = d2;
      sound = s;
    }
  });
  if (sound < 0) return null;
  const c = plan.clusters[sound]!;
  const values = [0, 1, 2, 3].map((j) => model.soundValues[4 * sound + j] ?? NaN) as HoverInfo['values'];
  const m = model.soundCenters[2 * sound]!;
  const v = model.soundCenters[2 * sound + 1]!;
  return {
    kind: 'sound',
    x: c.center.x,
    y: c.center.y,
    index: sound,
    t_s: NaN,
    mean_khz: m,
    variance_khz2: v,
    values,
    lines: [`${c.label} (training sound)`, `mean ${fmt(m, 3)} kHz, variance ${fmt(v, 3)} kHz²`, valueLines(values)],
  };
}
