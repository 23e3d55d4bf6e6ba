// What to draw for one predictor surface as a heat map over the moment space R (the paper's
// Figure 5): the surface's grid as an RGBA image (diverging colour scale over [-1, 1]), the
// track on top, the current pulse, a colour bar and axes. Pure; views/paint.ts draws it.

import type { ModelViewColumns, SurfaceTrack } from '../../shared/protocol.ts';
import type { Axis, Margins, Rect } from '../plot.ts';
import { heatColor, PARAMS, type ParamName, type Rgb } from './colors.ts';
import { axisOf, indexOfPulse, innerArea, linearMap, markerCrossesEdge, placeTrack, pulseAt, trackKey, type PlacedTrack } from './geometry.ts';

export const HEAT_MARGINS: Margins = { left: 40, right: 40, top: 20, bottom: 30 };

/** Values marked on the colour bar. */
export const COLOR_BAR_TICKS = [-1, -0.5, 0, 0.5, 1] as const;

/** Colour stops of the colour bar's gradient. */
const COLOR_BAR_STOPS = 17;

export interface HeatMapPlan {
  width: number;
  height: number;
  /** "Jaw surface". */
  title: string;
  param: ParamName;
  /** Where the image is drawn: exactly R. */
  area: Rect;
  x: Axis;
  y: Axis;
  /**
   * The grid as straight-alpha RGBA8, `nx` × `ny`, top row first (highest variance), so it
   * can go into an ImageData as is; null without a model.
   */
  image: { nx: number; ny: number; rgba: Uint8ClampedArray } | null;
  /** Track in CSS pixels (clamped into R, as the surfaces read it), interleaved x, y. */
  track: Float32Array;
  /** Pulse index of each track point. */
  pulse: Int32Array;
  runStarts: number[];
  /** Names the track's points (geometry.ts trackKey): the four heat maps of a file share them. */
  trackKey: string;
  /** The current pulse; `clip`: its marker crosses the area's edge (geometry.ts markerCrossesEdge). */
  current: { x: number; y: number; value: number; clip: boolean } | null;
  /** The scale: `colors` run evenly from -1 (bottom) to +1 (top). */
  colorBar: { rect: Rect; ticks: { value: number; px: number; label: string }[]; colors: Rgb[] };
}

export interface HeatMapInput {
  model: ModelViewColumns | null;
  track: SurfaceTrack | null;
  param: ParamName;
  current_s: number | null;
}

/** "Jaw surface", the accessible name and title of a heat map. */
export function surfaceTitle(param: ParamName): string {
  return `${param[0]!.toUpperCase()}${param.slice(1)} surface`;
}

/** RGBA image of plane `p` of the grid, flipped so the first row is the highest variance. */
export function gridImage(planes: Float32Array, nx: number, ny: number, p: number): Uint8ClampedArray {
  const rgba = new Uint8ClampedArray(4 * nx * ny);
  const base = p * nx * ny;
  for (let iy = 0; iy < ny; iy++) {
    const row = ny - 1 - iy;
    for (let ix = 0; ix < nx; ix++) {
      const [r, g, b] = heatColor(planes[base + iy * nx + ix] ?? NaN);
      const o = 4 * (row * nx + ix);
      rgba[o] = r;
      rgba[o + 1] = g;
      rgba[o + 2] = b;
      rgba[o + 3] = 255;
    }
  }
  return rgba;
}

/** The current pulse of a plan made for the same data (cheap: for every animation frame). */
export function heatMapCurrent(plan: HeatMapPlan, input: HeatMapInput): HeatMapPlan['current'] {
  const { track } = input;
  if (!track || input.current_s === null) return null;
  const i = pulseAt(track.t_s, track.period_s, input.current_s);
  const k = i >= 0 ? indexOfPulse(plan.pulse, i) : -1;
  if (k < 0) return null;
  const p = PARAMS.indexOf(input.param);
  const x = plan.track[2 * k]!;
  const y = plan.track[2 * k + 1]!;
  return { x, y, value: track.values[4 * i + p] ?? NaN, clip: markerCrossesEdge(plan.area, x, y) };
}

/**
 * The last track placed: the four heat maps of a file place the same track on the same R at
 * the same size (the same key), so three of them take the first one's points.
 */
let lastPlaced: (PlacedTrack & { key: string }) | null = null;

export function heatMapPlan(input: HeatMapInput, width: number, height: number, margins = HEAT_MARGINS): HeatMapPlan {
  const { model, track, param } = input;
  const p = PARAMS.indexOf(param);
  const area = innerArea(width, height, margins);
  const R = model?.rect;
  const ok = R !== undefined && R.length === 4 && R[1]! > R[0]! && R[3]! > R[2]!;
  const xRange = ok ? { min: R[0]!, max: R[1]! } : { min: 0, max: 1 };
  const yRange = ok ? { min: R[2]!, max: R[3]! } : { min: 0, max: 1 };
  const toX = linearMap(xRange, area.x, area.x + area.width);
  const toY = linearMap(yRange, area.y + area.height, area.y);

  let image: HeatMapPlan['image'] = null;
  if (model && ok) {
    const { nx, ny, planes } = model.grid;
    if (nx > 0 && ny > 0 && planes.length >= 4 * nx * ny) image = { nx, ny, rgba: gridImage(planes, nx, ny, p) };
  }

  const key = trackKey(track, 'heat', xRange.min, xRange.max, yRange.min, yRange.max, area.x, area.y, area.width, area.height);
  const placed = lastPlaced?.key === key ? lastPlaced : (lastPlaced = { key, ...placeTrack(track, toX, toY, true) });
  const bar: Rect = { x: area.x + area.width + 10, y: area.y, width: 8, height: area.height };
  const toBar = linearMap({ min: -1, max: 1 }, bar.y + bar.height, bar.y);
  const plan: HeatMapPlan = {
    width,
    height,
    title: surfaceTitle(param),
    param,
    area,
    x: axisOf(xRange, 'mean (kHz)', toX, 3),
    y: axisOf(yRange, 'variance (kHz²)', toY, 3),
    image,
    track: placed.points,
    pulse: placed.pulse,
    runStarts: placed.runStarts,
    trackKey: key,
    current: null,
    colorBar: {
      rect: bar,
      ticks: COLOR_BAR_TICKS.map((value) => ({ value, px: toBar(value), label: value.toString() })),
      colors: Array.from({ length: COLOR_BAR_STOPS }, (_, i) => heatColor(-1 + (2 * i) / (COLOR_BAR_STOPS - 1))),
    },
  };
  plan.current = heatMapCurrent(plan, input);
  return plan;
}
