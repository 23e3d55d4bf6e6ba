// What the Train and Live pages add to the shared moment-plane view (views/mount.ts):
// the takes' clusters before any model exists, and a live tail that fades with age, drawn on
// a transparent canvas stacked over the plane with the plane's own axes.

import type { ModelViewColumns } from '../../shared/protocol.ts';
import { LIVE_FIELDS, LIVE_ROW } from '../../shared/voice-protocol.ts';
import type { MomentPlanePlan } from '../views/momentPlane.ts';

/** The sounds in the paper's order. */
export const SOUND_IDS = ['aa', 'ee', 'oo', 'ey', 'ae', 'o', 'z', 'zh'] as const;

export interface PlanePoints {
  sound: string;
  mean_khz: ArrayLike<number>;
  variance_khz2: ArrayLike<number>;
}

function median(v: number[]): number {
  if (v.length === 0) return NaN;
  const s = [...v].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m]! : (s[m - 1]! + s[m]!) / 2;
}

/** Robust centre and σ (median, 1.4826 × median absolute deviation). */
export function robustStats(v: number[]): { center: number; spread: number } {
  const center = median(v);
  return { center, spread: 1.4826 * median(v.map((x) => Math.abs(x - center))) };
}

/**
 * The view data of a set of takes: each sound's pulses as its cluster, its robust centre and
 * spread, and the bounding box of all pulses as the plotted region (no triangulation, no surfaces).
 */
export function takesView(points: PlanePoints[], name = 'takes so far'): ModelViewColumns {
  const soundIds = SOUND_IDS.filter((s) => points.some((p) => p.sound === s && p.mean_khz.length > 0));
  const xs: number[] = [];
  const ys: number[] = [];
  const owner: number[] = [];
  const centers: number[] = [];
  const spreads: number[] = [];
  soundIds.forEach((id, k) => {
    const m: number[] = [];
    const v: number[] = [];
    for (const p of points.filter((q) => q.sound === id)) {
      for (let i = 0; i < p.mean_khz.length; i++) {
        const a = p.mean_khz[i]!;
        const b = p.variance_khz2[i]!;
        if (!Number.isFinite(a) || !Number.isFinite(b)) continue;
        m.push(a);
        v.push(b);
        owner.push(k);
      }
    }
    xs.push(...m);
    ys.push(...v);
    const sm = robustStats(m);
    const sv = robustStats(v);
    centers.push(sm.center, sv.center);
    spreads.push(sm.spread, sv.spread);
  });
  const cluster = new Float64Array(2 * xs.length);
  xs.forEach((x, i) => {
    cluster[2 * i] = x;
    cluster[2 * i + 1] = ys[i]!;
  });
  const rect =
    xs.length > 1
      ? Float64Array.from([Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)])
      : new Float64Array(0);
  return {
    name,
    soundIds: [...soundIds],
    soundCenters: Float64Array.from(centers),
    soundSpreads: Float64Array.from(spreads),
    soundValues: new Float32Array(4 * soundIds.length),
    clusterPoints: cluster,
    clusterPointSounds: Uint8Array.from(owner),
    vertices: new Float64Array(0),
    vertexIsData: new Uint8Array(0),
    triangles: new Uint32Array(0),
    rect,
    grid: { nx: 0, ny: 0, planes: new Float32Array(0) },
  };
}

/** A point of the live tail: where the model reads the pulse, and when it arrived. */
export interface TailPoint {
  mean_khz: number;
  variance_khz2: number;
  t_s: number;
}

/** The live tail, drawn over the plane's canvas in the plane's coordinates. */
export class TailOverlay {
  private readonly points: TailPoint[] = [];

  constructor(
    private readonly canvas: HTMLCanvasElement,
    private readonly color: string,
    /** Age (s) at which a point has faded out. */
    readonly tail_s = 1.5,
  ) {}

  push(p: TailPoint): void {
    this.points.push(p);
  }

  /** Adds `count` live pulse rows (voice-protocol layout) at the positions the model reads them. */
  pushRows(rows: Float64Array, count: number): void {
    for (let i = 0; i < count; i++) {
      const r = i * LIVE_FIELDS;
      this.points.push({
        mean_khz: rows[r + LIVE_ROW.adaptedMean_khz]!,
        variance_khz2: rows[r + LIVE_ROW.adaptedVariance_khz2]!,
        t_s: rows[r + LIVE_ROW.t_s]!,
      });
    }
  }

  clear(): void {
    this.points.length = 0;
  }

  get length(): number {
    return this.points.length;
  }

  /** Redraws the tail as of stream time `now_s` on `plan`'s axes. */
  draw(plan: MomentPlanePlan | null, now_s: number): void {
    while (this.points.length > 0 && now_s - this.points[0]!.t_s > this.tail_s) this.points.shift();
    const c = this.canvas;
    const ratio = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(c.clientWidth));
    const h = Math.max(1, Math.round(c.clientHeight));
    if (c.width !== Math.round(w * ratio) || c.height !== Math.round(h * ratio)) {
      c.width = Math.round(w * ratio);
      c.height = Math.round(h * ratio);
    }
    const ctx = c.getContext('2d');
    if (!ctx) return;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, c.width, c.height);
    if (!plan) return;
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    const { area, x, y } = plan;
    const toX = (m: number) => area.x + ((m - x.range.min) / (x.range.max - x.range.min || 1)) * area.width;
    const toY = (v: number) => area.y + area.height - ((v - y.range.min) / (y.range.max - y.range.min || 1)) * area.height;
    ctx.save();
    ctx.beginPath();
    ctx.rect(area.x, area.y, area.width, area.height);
    ctx.clip();
    ctx.fillStyle = this.color;
    ctx.strokeStyle = this.color;
    let prev: { x: number; y: number } | null = null;
    for (const p of this.points) {
      if (!Number.isFinite(p.mean_khz) || !Number.isFinite(p.variance_khz2)) {
        prev = null;
        continue;
      }
      const alpha = Math.max(0, 1 - (now_s - p.t_s) / this.tail_s);
      const px = toX(p.mean_khz);
      const py = toY(p.variance_khz2);
      ctx.globalAlpha = alpha;
      if (prev) {
        ctx.globalAlpha = alpha * 0.5;
        ctx.beginPath();
        ctx.moveTo(prev.x, prev.y);
        ctx.lineTo(px, py);
        ctx.stroke();
        ctx.globalAlpha = alpha;
      }
      ctx.beginPath();
      ctx.arc(px, py, 2.5, 0, 2 * Math.PI);
      ctx.fill();
      prev = { x: px, y: py };
    }
    const last = this.points[this.points.length - 1];
    if (last && Number.isFinite(last.mean_khz)) {
      ctx.globalAlpha = 1;
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(toX(last.mean_khz), toY(last.variance_khz2), 6, 0, 2 * Math.PI);
      ctx.stroke();
    }
    ctx.restore();
  }
}

/** Shows a live message's level on the page's meter (#level) and its text (#level-text). */
export function showLevel(levelDbfs: number, voiced: boolean, f0_hz: number): void {
  const level = Number.isFinite(levelDbfs) ? Math.max(-60, Math.min(0, levelDbfs)) : -60;
  const meter = document.getElementById('level') as HTMLMeterElement | null;
  if (meter) meter.value = level;
  const text = document.getElementById('level-text');
  if (text) text.textContent = `${level.toFixed(0)} dBFS${voiced ? `, voiced ${f0_hz.toFixed(0)} Hz` : ''}`;
}
