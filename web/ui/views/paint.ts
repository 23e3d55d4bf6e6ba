// Painters: each draws a plan on a 2-D context in CSS pixels and decides nothing. Every view
// has a static layer (redrawn when data or size change) and an overlay (the current pulse,
// the hover box, the playhead) drawn on top each frame, so playback costs one blit.

import type { Axis, Rect } from '../plot.ts';
import { TRACK_COLOR } from './colors.ts';
import type { HeatMapPlan } from './surfaces.ts';
import type { MomentPlanePlan } from './momentPlane.ts';
import type { TimelinePlan } from './timelineView.ts';
import { rasterizeTrack, rgbaOf, type TrackRasterInput } from '../../shared/track-raster.ts';
import type { TrackRasterSource } from './rasters.ts';
import { GlyphSprites } from './readout.ts';

type Ctx = CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D;

const INK = {
  background: '#ffffff',
  area: '#f7f8fa',
  grid: '#e3e6eb',
  axis: '#5b6270',
  rectFill: 'rgba(64, 120, 220, 0.06)',
  rectEdge: 'rgba(64, 120, 220, 0.7)',
  edges: 'rgba(90, 100, 120, 0.35)',
  track: TRACK_COLOR.line,
  trackPoint: TRACK_COLOR.point,
  current: '#111111',
  currentRing: '#ffd400',
  tooltip: 'rgba(255, 255, 255, 0.94)',
  closure: 'rgba(60, 60, 60, 0.16)',
  zero: '#c9ced6',
  playhead: '#d00000',
} as const;

const FONT = '11px system-ui, sans-serif';

function clipTo(ctx: Ctx, r: Rect): void {
  ctx.beginPath();
  ctx.rect(r.x, r.y, r.width, r.height);
  ctx.clip();
}

function gridLines(ctx: Ctx, area: Rect, x: Axis | null, y: Axis | null): void {
  ctx.strokeStyle = INK.grid;
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (const t of x?.ticks ?? []) {
    ctx.moveTo(Math.round(t.px) + 0.5, area.y);
    ctx.lineTo(Math.round(t.px) + 0.5, area.y + area.height);
  }
  for (const t of y?.ticks ?? []) {
    ctx.moveTo(area.x, Math.round(t.px) + 0.5);
    ctx.lineTo(area.x + area.width, Math.round(t.px) + 0.5);
  }
  ctx.stroke();
}

function axisLabels(ctx: Ctx, area: Rect, x: Axis | null, y: Axis | null, titles: boolean): void {
  ctx.fillStyle = INK.axis;
  ctx.font = FONT;
  if (x) {
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    for (const t of x.ticks) ctx.fillText(t.label, t.px, area.y + area.height + 4);
    if (titles) ctx.fillText(x.label, area.x + area.width / 2, area.y + area.height + 18);
  }
  if (y) {
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    for (const t of y.ticks) ctx.fillText(t.label, area.x - 5, t.px);
    if (titles) {
      ctx.save();
      ctx.translate(11, area.y + area.height / 2);
      ctx.rotate(-Math.PI / 2);
      ctx.textAlign = 'center';
      ctx.fillText(y.label, 0, 0);
      ctx.restore();
    }
  }
}

/** Points per path: the rasteriser's cost grows faster than linearly with one path's size. */
const PATH_CHUNK = 1024;

function polylineRuns(ctx: Ctx, points: Float32Array, runStarts: readonly number[]): void {
  const starts = new Set(runStarts);
  let inPath = 0;
  ctx.beginPath();
  for (let i = 0; i < points.length / 2; i++) {
    const x = points[2 * i]!;
    const y = points[2 * i + 1]!;
    if (starts.has(i) || i === 0) {
      ctx.moveTo(x, y);
    } else {
      ctx.lineTo(x, y);
      if (++inPath === PATH_CHUNK) {
        ctx.stroke();
        ctx.beginPath();
        ctx.moveTo(x, y);
        inPath = 0;
      }
    }
  }
  ctx.stroke();
}

function dots(ctx: Ctx, points: Float32Array, radius: number): void {
  let inPath = 0;
  ctx.beginPath();
  for (let i = 0; i < points.length; i += 2) {
    ctx.moveTo(points[i]! + radius, points[i + 1]!);
    ctx.arc(points[i]!, points[i + 1]!, radius, 0, 2 * Math.PI);
    if (++inPath === PATH_CHUNK) {
      ctx.fill();
      ctx.beginPath();
      inPath = 0;
    }
  }
  ctx.fill();
}

/** Above this many pulses a track is rasterised in JS (bounded by pixels), not stroked path by path. */
export const RASTER_TRACK_POINTS = 4000;

/** Ink of a track: line and dot colours (CSS) and the dot radius (CSS pixels). */
interface TrackInk {
  line: string;
  dot: string;
  radius: number;
}

/**
 * A long file's track as pixels (shared/track-raster.ts, at the canvas' device resolution),
 * drawn with one drawImage. With a `source` the pixels are made in the raster worker: until
 * they arrive the track is left out (the source repaints the view then). Without one they
 * are made here.
 */
function rasterTrack(ctx: Ctx, points: Float32Array, runStarts: readonly number[], ink: TrackInk, key: string, source?: TrackRasterSource): void {
  const { width, height } = ctx.canvas;
  const t = ctx.getTransform();
  const input = (): TrackRasterInput => ({
    points,
    runStarts,
    transform: { a: t.a, d: t.d, e: t.e, f: t.f },
    width: Math.max(1, width),
    height: Math.max(1, height),
    line: rgbaOf(ink.line),
    dot: rgbaOf(ink.dot),
    radius: ink.radius,
  });
  let layer: CanvasImageSource | null;
  if (source) {
    layer = source(`${key} ${width}x${height} ${t.a} ${t.d} ${t.e} ${t.f} ${ink.line} ${ink.dot} ${ink.radius}`, input);
  } else {
    const made = input();
    const c = new OffscreenCanvas(made.width, made.height);
    c.getContext('2d')?.putImageData(new ImageData(rasterizeTrack(made), made.width, made.height), 0, 0);
    layer = c;
  }
  if (!layer) return;
  ctx.save();
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.drawImage(layer, 0, 0);
  ctx.restore();
}

/**
 * The file's track: its pulses joined within voiced runs, and a dot on each. `key` names the
 * points (the same key, the same points) for the raster of a long track.
 */
function track(ctx: Ctx, points: Float32Array, runStarts: readonly number[], ink: TrackInk, key: string, source?: TrackRasterSource): void {
  if (points.length / 2 > RASTER_TRACK_POINTS) {
    rasterTrack(ctx, points, runStarts, ink, key, source);
    return;
  }
  ctx.strokeStyle = ink.line;
  ctx.lineWidth = 1;
  polylineRuns(ctx, points, runStarts);
  ctx.fillStyle = ink.dot;
  dots(ctx, points, ink.radius);
}

/**
 * The current-pulse marker, clipped to `area` when the plan says it crosses the edge (a clip
 * needs a saved state, which the canvas allocates: most markers are drawn without).
 */
function marker(ctx: Ctx, at: { x: number; y: number; clip: boolean }, area: Rect): void {
  if (at.clip) {
    ctx.save();
    clipTo(ctx, area);
  }
  ring(ctx, at.x, at.y);
  if (at.clip) ctx.restore();
}

function ring(ctx: Ctx, x: number, y: number): void {
  ctx.beginPath();
  ctx.arc(x, y, 6, 0, 2 * Math.PI);
  ctx.fillStyle = INK.currentRing;
  ctx.fill();
  ctx.lineWidth = 2;
  ctx.strokeStyle = INK.current;
  ctx.stroke();
}

export function paintMomentPlaneStatic(ctx: Ctx, plan: MomentPlanePlan, rasters?: TrackRasterSource): void {
  const { area } = plan;
  ctx.fillStyle = INK.background;
  ctx.fillRect(0, 0, plan.width, plan.height);
  ctx.fillStyle = INK.area;
  ctx.fillRect(area.x, area.y, area.width, area.height);
  ctx.save();
  clipTo(ctx, area);
  gridLines(ctx, area, plan.x, plan.y);
  if (plan.rect) {
    const r = plan.rect;
    ctx.fillStyle = INK.rectFill;
    ctx.fillRect(r.x, r.y, r.width, r.height);
  }
  // Triangulation.
  ctx.strokeStyle = INK.edges;
  ctx.lineWidth = 1;
  ctx.beginPath();
  const e = plan.edges;
  for (let i = 0; i + 3 < e.length; i += 4) {
    ctx.moveTo(e[i]!, e[i + 1]!);
    ctx.lineTo(e[i + 2]!, e[i + 3]!);
  }
  ctx.stroke();
  if (plan.rect) {
    const r = plan.rect;
    ctx.strokeStyle = INK.rectEdge;
    ctx.setLineDash([5, 3]);
    ctx.strokeRect(r.x, r.y, r.width, r.height);
    ctx.setLineDash([]);
  }
  // Clusters: σ ellipse, points, centre.
  for (const c of plan.clusters) {
    ctx.fillStyle = c.color;
    ctx.strokeStyle = c.color;
    ctx.globalAlpha = 0.14;
    ctx.beginPath();
    ctx.ellipse(c.center.x, c.center.y, Math.max(2, c.spread.rx), Math.max(2, c.spread.ry), 0, 0, 2 * Math.PI);
    ctx.fill();
    ctx.globalAlpha = 1;
    dots(ctx, c.points, 3);
  }
  // Track.
  track(ctx, plan.track.points, plan.track.runStarts, { line: INK.track, dot: INK.trackPoint, radius: 1.6 }, plan.track.key, rasters);
  // Labels above everything in the area.
  ctx.font = 'bold 12px system-ui, sans-serif';
  ctx.textAlign = 'left';
  ctx.textBaseline = 'bottom';
  for (const c of plan.clusters) {
    ctx.lineWidth = 3;
    ctx.strokeStyle = 'rgba(255,255,255,0.85)';
    ctx.strokeText(c.label, c.labelAt.x, c.labelAt.y);
    ctx.fillStyle = c.color;
    ctx.fillText(c.label, c.labelAt.x, c.labelAt.y);
  }
  ctx.restore();
  ctx.strokeStyle = INK.axis;
  ctx.lineWidth = 1;
  ctx.strokeRect(area.x + 0.5, area.y + 0.5, area.width - 1, area.height - 1);
  axisLabels(ctx, area, plan.x, plan.y, true);
}

function tooltip(ctx: Ctx, plan: { width: number; height: number }, x: number, y: number, lines: string[]): void {
  ctx.font = FONT;
  const w = Math.max(...lines.map((l) => ctx.measureText(l).width)) + 10;
  const h = lines.length * 14 + 6;
  const bx = x + 10 + w > plan.width ? x - 10 - w : x + 10;
  const by = Math.min(Math.max(0, y - h - 6), plan.height - h);
  ctx.fillStyle = INK.tooltip;
  ctx.strokeStyle = INK.axis;
  ctx.lineWidth = 1;
  ctx.fillRect(bx, by, w, h);
  ctx.strokeRect(bx + 0.5, by + 0.5, w - 1, h - 1);
  ctx.fillStyle = '#111';
  ctx.textAlign = 'left';
  ctx.textBaseline = 'top';
  lines.forEach((l, i) => ctx.fillText(l, bx + 5, by + 4 + 14 * i));
}

export function paintMomentPlaneOverlay(ctx: Ctx, plan: MomentPlanePlan): void {
  if (plan.current) marker(ctx, plan.current, plan.area);
  const h = plan.hover;
  if (h) {
    ctx.beginPath();
    ctx.arc(h.x, h.y, 4, 0, 2 * Math.PI);
    ctx.strokeStyle = INK.current;
    ctx.lineWidth = 1.5;
    ctx.stroke();
    tooltip(ctx, plan, h.x, h.y, h.lines);
  }
}

/** A canvas holding `rgba` at its own size, to be scaled onto the plot. */
function imageCanvas(nx: number, ny: number, rgba: Uint8ClampedArray): OffscreenCanvas | null {
  if (typeof OffscreenCanvas === 'undefined') return null;
  const c = new OffscreenCanvas(nx, ny);
  const x = c.getContext('2d');
  if (!x) return null;
  const data = new ImageData(nx, ny);
  data.data.set(rgba);
  x.putImageData(data, 0, 0);
  return c;
}

export function paintHeatMapStatic(ctx: Ctx, plan: HeatMapPlan, rasters?: TrackRasterSource): void {
  const { area } = plan;
  valueLabelSprites(globalThis.devicePixelRatio || 1); // made here, not in a playback frame
  ctx.fillStyle = INK.background;
  ctx.fillRect(0, 0, plan.width, plan.height);
  ctx.fillStyle = INK.area;
  ctx.fillRect(area.x, area.y, area.width, area.height);
  if (plan.image) {
    const img = imageCanvas(plan.image.nx, plan.image.ny, plan.image.rgba);
    if (img) {
      ctx.imageSmoothingEnabled = true;
      ctx.drawImage(img, area.x, area.y, area.width, area.height);
    }
  }
  ctx.save();
  clipTo(ctx, area);
  track(ctx, plan.track, plan.runStarts, { line: 'rgba(0, 0, 0, 0.45)', dot: 'rgba(0, 0, 0, 0.6)', radius: 1.3 }, plan.trackKey, rasters);
  ctx.restore();
  ctx.strokeStyle = INK.axis;
  ctx.strokeRect(area.x + 0.5, area.y + 0.5, area.width - 1, area.height - 1);
  axisLabels(ctx, area, plan.x, plan.y, false);
  // Title.
  ctx.fillStyle = '#222';
  ctx.font = 'bold 12px system-ui, sans-serif';
  ctx.textAlign = 'left';
  ctx.textBaseline = 'bottom';
  ctx.fillText(plan.title, area.x, area.y - 4);
  // Colour bar.
  const bar = plan.colorBar.rect;
  if (plan.image) {
    const g = ctx.createLinearGradient(0, bar.y + bar.height, 0, bar.y);
    const stops = plan.colorBar.colors;
    stops.forEach((rgb, i) => g.addColorStop(i / Math.max(1, stops.length - 1), cssOf(rgb)));
    ctx.fillStyle = g;
    ctx.fillRect(bar.x, bar.y, bar.width, bar.height);
  }
  ctx.strokeStyle = INK.axis;
  ctx.strokeRect(bar.x + 0.5, bar.y + 0.5, bar.width - 1, bar.height - 1);
  ctx.fillStyle = INK.axis;
  ctx.font = '10px system-ui, sans-serif';
  ctx.textAlign = 'left';
  ctx.textBaseline = 'middle';
  for (const t of plan.colorBar.ticks) ctx.fillText(t.label, bar.x + bar.width + 3, t.px);
}

function cssOf(rgb: readonly [number, number, number]): string {
  return `rgb(${rgb[0]}, ${rgb[1]}, ${rgb[2]})`;
}

/** Height of a heat map's value label, CSS px (the sprite's cell: the text's bottom on its bottom). */
const VALUE_LABEL_PX = 16;
let valueLabels: GlyphSprites | null = null;

/**
 * The value labels' sprites at a device scale, shared by the four maps: a value is drawn from
 * its sprite, as fillText of a new string in every frame allocates in the page's
 * garbage-collected heap (some 203 labels: −1.00 to 1.00, −0.00 and the dash).
 */
function valueLabelSprites(scale: number): GlyphSprites {
  if (!valueLabels || valueLabels.scale !== scale) {
    valueLabels = new GlyphSprites(FONT, '#222', scale, VALUE_LABEL_PX, 'bottom');
    // All of them at once, in the static repaint that calls this first (before playback).
    const labels = ['–', '-0.00'];
    for (let k = -100; k <= 100; k++) labels.push((k / 100).toFixed(2));
    valueLabels.prepare(labels);
  }
  return valueLabels;
}

export function paintHeatMapOverlay(ctx: Ctx, plan: HeatMapPlan): void {
  if (!plan.current) return;
  marker(ctx, plan.current, plan.area);
  const v = plan.current.value;
  // The scale LayeredCanvas draws at (getTransform() would allocate a matrix each frame).
  const labels = valueLabelSprites(globalThis.devicePixelRatio || 1);
  const text = Number.isFinite(v) ? v.toFixed(2) : '–';
  // Right-aligned on the area's right edge, its bottom 4 px above the area.
  labels.draw(ctx, text, plan.area.x + plan.area.width - labels.sprite(text).width, plan.area.y - 4 - VALUE_LABEL_PX);
}

export function paintTimelineStatic(ctx: Ctx, plan: TimelinePlan): void {
  const { area } = plan;
  ctx.fillStyle = INK.background;
  ctx.fillRect(0, 0, plan.width, plan.height);
  const w = plan.waveform.rect;
  ctx.fillStyle = INK.area;
  ctx.fillRect(w.x, w.y, w.width, w.height);
  const c = plan.curvesRect;
  ctx.fillRect(c.x, c.y, c.width, c.height);
  ctx.save();
  clipTo(ctx, area);
  gridLines(ctx, { x: area.x, y: area.y, width: area.width, height: area.height }, plan.xAxis, null);
  // Waveform.
  ctx.strokeStyle = '#3b4a5e';
  ctx.lineWidth = 1;
  ctx.beginPath();
  const col = plan.waveform.columns;
  for (let i = 0; i + 2 < col.length; i += 3) {
    ctx.moveTo(col[i]!, col[i + 1]!);
    ctx.lineTo(col[i]!, col[i + 2]!);
  }
  ctx.stroke();
  // Segments.
  // A colour at a time: a long file has thousands of segments, and a colour change per
  // rectangle costs more than the rectangle.
  const b = plan.segmentBand;
  for (const color of new Set(plan.segments.map((s) => s.color))) {
    ctx.fillStyle = color;
    for (const s of plan.segments) if (s.color === color) ctx.fillRect(s.x, b.y, s.width, b.height);
  }
  // Closures across the curves lane, and a tick on the band.
  ctx.fillStyle = INK.closure;
  for (const cl of plan.closures) ctx.fillRect(cl.x, c.y, cl.width, c.height);
  // Zero line and curves.
  ctx.strokeStyle = INK.zero;
  ctx.beginPath();
  ctx.moveTo(c.x, Math.round(plan.zeroY) + 0.5);
  ctx.lineTo(c.x + c.width, Math.round(plan.zeroY) + 0.5);
  ctx.stroke();
  for (const curve of plan.curves) {
    ctx.lineWidth = curve.lineWidth;
    ctx.strokeStyle = curve.color;
    ctx.beginPath();
    const p = curve.points;
    for (let i = 0; i + 1 < p.length; i += 2) {
      if (i === 0) ctx.moveTo(p[i]!, p[i + 1]!);
      else ctx.lineTo(p[i]!, p[i + 1]!);
    }
    ctx.stroke();
  }
  ctx.restore();
  ctx.strokeStyle = INK.axis;
  ctx.lineWidth = 1;
  ctx.strokeRect(w.x + 0.5, w.y + 0.5, w.width - 1, w.height - 1);
  ctx.strokeRect(c.x + 0.5, c.y + 0.5, c.width - 1, c.height - 1);
  axisLabels(ctx, area, plan.xAxis, null, false);
  // Lane names and the curve legend.
  ctx.font = '10px system-ui, sans-serif';
  ctx.textAlign = 'right';
  ctx.textBaseline = 'middle';
  ctx.fillStyle = INK.axis;
  ctx.fillText('wave', area.x - 5, w.y + w.height / 2);
  ctx.fillText('segments', area.x - 5, b.y + b.height / 2);
  plan.curves.forEach((curve, i) => {
    ctx.fillStyle = curve.color;
    ctx.fillText(curve.name, area.x - 5, c.y + 8 + i * 13);
  });
}

export function paintTimelineOverlay(ctx: Ctx, plan: TimelinePlan): void {
  if (plan.playheadX === null) return;
  const x = Math.round(plan.playheadX) + 0.5;
  ctx.strokeStyle = INK.playhead;
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(x, plan.area.y);
  ctx.lineTo(x, plan.area.y + plan.area.height);
  ctx.stroke();
}
