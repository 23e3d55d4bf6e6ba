// Mounts the views on canvases: each keeps its data, recomputes its plan when data or size
// change, paints the static layer into an offscreen buffer once, and on every time update
// only blits that buffer and paints the overlay (current pulse, hover, playhead).
// Redraws are coalesced to one per animation frame.

import type { ModelViewColumns, SurfaceTrack } from '../../shared/protocol.ts';
import type { Rect } from '../plot.ts';
import type { ParamName } from './colors.ts';
import { MARKER_REACH_PX, pulseAt } from './geometry.ts';
import { momentPlaneOverlay, momentPlanePlan, type MomentPlanePlan } from './momentPlane.ts';
import {
  paintHeatMapOverlay,
  paintHeatMapStatic,
  paintMomentPlaneOverlay,
  paintMomentPlaneStatic,
  paintTimelineOverlay,
  paintTimelineStatic,
} from './paint.ts';
import { onPixelRatioChange } from './pixel-ratio.ts';
import { trackRasterSource } from './rasters.ts';
import { heatMapCurrent, heatMapPlan, type HeatMapPlan } from './surfaces.ts';
import {
  timelinePlan,
  timelinePlayheadX,
  timelineXToTime,
  type TimelineInput,
  type TimelinePlan,
} from './timelineView.ts';

type Ctx2D = CanvasRenderingContext2D;

/** The box of the current-pulse marker, with 2 px to spare. */
function markerBox(at: { x: number; y: number }): Rect {
  const r = MARKER_REACH_PX + 2;
  return { x: at.x - r, y: at.y - r, width: 2 * r, height: 2 * r };
}

/**
 * The animation frame (its rAF timestamp) in which some view last repainted its static layer:
 * one static repaint per frame, so the views of a new file do not pile up into one long task.
 */
let staticPaintFrame = -1;

/**
 * Plans made ahead of their frame, one per task: a view whose data changed plans in a task of
 * its own (a 10-minute file's timeline plan is 36 000 frames a curve) and paints in the next
 * animation frame, so the plan, the page's layout and the painting do not add up in one task.
 */
const planQueue: (() => void)[] = [];
const planChannel = new MessageChannel();
planChannel.port1.onmessage = () => {
  planQueue.shift()?.();
  if (planQueue.length > 0) planChannel.port2.postMessage(null);
};
function queuePlan(job: () => void): void {
  planQueue.push(job);
  if (planQueue.length === 1) planChannel.port2.postMessage(null);
}

/**
 * A canvas with a cached static layer. `plan(width, height)` is called when the data or the
 * size changed; `paintStatic` and `paintOverlay` draw a plan in CSS pixels.
 */
class LayeredCanvas<P extends { width: number; height: number }> {
  private readonly layer = document.createElement('canvas');
  /**
   * The canvas' 2-D context, asked for once: each getContext call allocates in the page's
   * garbage-collected heap (some 0.2 KB), which in every playback frame adds up to collections.
   */
  private ctx: Ctx2D | null | undefined;
  private current: P | null = null;
  /** A plan made ahead for the changed data (queuePlan), with the CSS size it was made for. */
  private ahead: { plan: P; width: number; height: number } | null = null;
  private planQueued = false;
  /** Frames this static repaint has waited for a plan made ahead. */
  private waits = 0;
  private staticDirty = true;
  private frame = 0;
  private cssSize = { width: 0, height: 0 };
  /** The canvas' CSS size from its ResizeObserver (null until first read). */
  private observedSize: { width: number; height: number } | null = null;
  /** The boxes the overlay on the canvas covers now (null: unknown, redraw all next time). */
  private overlayRects: Rect[] | null = null;

  constructor(
    readonly canvas: HTMLCanvasElement,
    private readonly makePlan: (width: number, height: number) => P,
    private readonly paintStatic: (ctx: Ctx2D, plan: P) => void,
    private readonly paintOverlay: (ctx: Ctx2D, plan: P) => void,
    /** Updates the overlay part of a plan without a full re-plan (e.g. a new time). */
    private readonly refreshOverlay: (plan: P) => P = (plan) => plan,
    /**
     * CSS-pixel boxes holding everything `paintOverlay` draws for a plan, or null when they
     * are not known (then the whole canvas is redrawn). With them an overlay change restores
     * only the old and new boxes from the static layer, not the whole canvas.
     */
    private readonly overlayBounds: (plan: P) => Rect[] | null = () => null,
  ) {
    new ResizeObserver(() => {
      // Layout is current in a ResizeObserver callback, so reading the size here costs nothing.
      this.observedSize = this.clientSize();
      this.invalidate();
    }).observe(canvas);
    onPixelRatioChange(() => this.invalidate());
  }

  get plan(): P | null {
    return this.current;
  }

  /** The data changed: re-plan (ahead, in a task of its own) and repaint everything. */
  invalidate(): void {
    this.staticDirty = true;
    this.ahead = null;
    this.planAhead();
    this.schedule();
  }

  /** Queues the making of a plan for the data and size of now, unless one is queued. */
  private planAhead(): void {
    if (this.planQueued) return;
    this.planQueued = true;
    queuePlan(() => {
      this.planQueued = false;
      if (this.ahead) return;
      const { width, height } = this.cssNow();
      this.ahead = { plan: this.makePlan(width, height), width, height };
    });
  }

  /**
   * The canvas' CSS size now, whole pixels, at least 1: as the ResizeObserver last saw it.
   * Reading `clientWidth` in every draw instead forced a layout of the page in each playback
   * frame (the readout's text changes in the same frame), about 0.5 ms of the main thread.
   */
  private cssNow(): { width: number; height: number } {
    this.observedSize ??= this.clientSize(); // before the observer's first report
    return this.observedSize;
  }

  private clientSize(): { width: number; height: number } {
    return { width: Math.max(1, Math.round(this.canvas.clientWidth)), height: Math.max(1, Math.round(this.canvas.clientHeight)) };
  }

  /** Only the overlay changed. */
  overlay(): void {
    this.schedule();
  }

  /**
   * Only the overlay changed, and it belongs to the picture being made now (the playback
   * tick's animation frame): drawn at once, so every view shows the same instant as the
   * mouth; a pending static repaint still waits for its own frame.
   */
  overlayNow(): void {
    if (this.staticDirty || !this.current) {
      this.schedule();
      return;
    }
    if (this.frame) cancelAnimationFrame(this.frame);
    this.frame = 0;
    this.draw();
  }

  /** Draw now (tests and the first paint call this rather than waiting a frame). */
  drawNow(): void {
    if (this.frame) cancelAnimationFrame(this.frame);
    this.frame = 0;
    this.draw();
  }

  private schedule(): void {
    if (!this.frame) this.frame = requestAnimationFrame((frameTime) => {
      this.frame = 0;
      this.draw(frameTime);
    });
  }

  /** Draws now; in an animation frame (`frameTime`) a static repaint waits if another view did one this frame. */
  private draw(frameTime?: number): void {
    const ratio = window.devicePixelRatio || 1;
    const { width, height } = this.cssNow();
    const needsStatic = width !== this.cssSize.width || height !== this.cssSize.height || this.staticDirty || !this.current;
    if (needsStatic && frameTime !== undefined) {
      const ahead = this.ahead;
      const planned = ahead !== null && ahead.width === width && ahead.height === height;
      // No plan for this size yet: it is made in a task of its own first (twice at most, in
      // case the size keeps changing; then it is made here).
      if (!planned && this.waits < 2) {
        this.waits++;
        this.ahead = null;
        this.planAhead();
        this.schedule();
        return;
      }
      if (staticPaintFrame === frameTime) {
        this.schedule();
        return;
      }
      staticPaintFrame = frameTime;
    }
    if (needsStatic || !this.current) {
      this.cssSize = { width, height };
      for (const c of [this.canvas, this.layer]) {
        c.width = Math.round(width * ratio);
        c.height = Math.round(height * ratio);
      }
      const ahead = this.ahead;
      // A plan made ahead is brought to the present time and pointer.
      this.current =
        ahead && ahead.width === width && ahead.height === height ? this.refreshOverlay(ahead.plan) : this.makePlan(width, height);
      this.ahead = null;
      const lctx = this.layer.getContext('2d');
      if (lctx) {
        lctx.setTransform(ratio, 0, 0, ratio, 0, 0);
        this.paintStatic(lctx, this.current);
      }
      this.staticDirty = false;
      this.waits = 0;
      this.overlayRects = null;
    } else {
      this.current = this.refreshOverlay(this.current);
    }
    const ctx = (this.ctx ??= this.canvas.getContext('2d'));
    if (!ctx) return;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    const next = this.overlayBounds(this.current);
    if (this.overlayRects && next) {
      // Only the old and the new overlay boxes change.
      for (const r of [...this.overlayRects, ...next]) {
        const x = Math.max(0, Math.floor(r.x * ratio) - 1);
        const y = Math.max(0, Math.floor(r.y * ratio) - 1);
        const w = Math.min(this.canvas.width, Math.ceil((r.x + r.width) * ratio) + 1) - x;
        const h = Math.min(this.canvas.height, Math.ceil((r.y + r.height) * ratio) + 1) - y;
        if (w <= 0 || h <= 0) continue;
        ctx.clearRect(x, y, w, h);
        ctx.drawImage(this.layer, x, y, w, h, x, y, w, h);
      }
    } else {
      ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
      ctx.drawImage(this.layer, 0, 0);
    }
    this.overlayRects = next;
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    this.paintOverlay(ctx, this.current);
  }
}

/** What the moment plane and the heat maps hold: a model, a file's track, a time. */
interface ModelTrackState {
  model: ModelViewColumns | null;
  track: SurfaceTrack | null;
  current_s: number | null;
}

/**
 * The handle both plane views give the app: new data re-describes the canvas and re-plans it,
 * a new time only repaints the overlay.
 */
function modelTrackHandle<P extends { width: number; height: number }>(
  state: ModelTrackState,
  layered: LayeredCanvas<P>,
  describe: () => void,
) {
  let shownPulse = -2;
  return {
    setModel(model: ModelViewColumns | null) {
      state.model = model;
      describe();
      layered.invalidate();
    },
    setTrack(track: SurfaceTrack | null) {
      state.track = track;
      shownPulse = -2;
      describe();
      layered.invalidate();
    },
    setCurrent(t_s: number | null) {
      if (t_s === state.current_s) return;
      state.current_s = t_s;
      // The overlay only changes when another pulse is sounding: most frames draw nothing.
      const pulse = state.track && t_s !== null ? pulseAt(state.track.t_s, state.track.period_s, t_s) : -1;
      if (pulse === shownPulse) return;
      shownPulse = pulse;
      layered.overlayNow();
    },
    get plan() {
      return layered.plan;
    },
    drawNow: () => layered.drawNow(),
  };
}

export interface MomentPlaneView {
  setModel(model: ModelViewColumns | null): void;
  setTrack(track: SurfaceTrack | null): void;
  /** Playback time (seconds) whose pulse is highlighted, or null. */
  setCurrent(t_s: number | null): void;
  readonly plan: MomentPlanePlan | null;
  drawNow(): void;
}

export function mountMomentPlane(canvas: HTMLCanvasElement): MomentPlaneView {
  const state: Parameters<typeof momentPlanePlan>[0] = { model: null, track: null, current_s: null, pointer: null };
  const overlayOf = (plan: MomentPlanePlan): MomentPlanePlan => ({ ...plan, ...momentPlaneOverlay(plan, state) });
  // A long track's raster is made in the raster worker; the plane repaints when it arrives.
  const rasters = trackRasterSource(() => layered.invalidate());
  const layered: LayeredCanvas<MomentPlanePlan> = new LayeredCanvas(
    canvas,
    (w, h) => momentPlanePlan(state, w, h),
    (ctx, plan) => paintMomentPlaneStatic(ctx, plan, rasters),
    paintMomentPlaneOverlay,
    overlayOf,
    // The current-pulse ring (radius 6, 2 px line); a hover tooltip is redrawn in full.
    (plan) => (plan.hover ? null : plan.current ? [markerBox(plan.current)] : []),
  );
  const describe = () => {
    const pulses = state.track?.t_s.length ?? 0;
    const sounds = state.model?.soundIds.join(', ') ?? 'none';
    canvas.setAttribute(
      'aria-description',
      `Training clusters (${sounds}), the triangulation of the predictor surfaces, the moment space R` +
        (pulses ? `, and ${pulses} pulses of the file` : ''),
    );
  };
  canvas.addEventListener('pointermove', (e) => {
    const r = canvas.getBoundingClientRect();
    state.pointer = { x: e.clientX - r.left, y: e.clientY - r.top };
    layered.overlay();
  });
  canvas.addEventListener('pointerleave', () => {
    state.pointer = null;
    layered.overlay();
  });
  return modelTrackHandle(state, layered, describe);
}

export interface HeatMapView {
  setModel(model: ModelViewColumns | null): void;
  setTrack(track: SurfaceTrack | null): void;
  setCurrent(t_s: number | null): void;
  readonly plan: HeatMapPlan | null;
  drawNow(): void;
}

export function mountHeatMap(canvas: HTMLCanvasElement, param: ParamName): HeatMapView {
  const state: Parameters<typeof heatMapPlan>[0] = { model: null, track: null, param, current_s: null };
  const rasters = trackRasterSource(() => layered.invalidate());
  const layered: LayeredCanvas<HeatMapPlan> = new LayeredCanvas(
    canvas,
    (w, h) => heatMapPlan(state, w, h),
    (ctx, plan) => paintHeatMapStatic(ctx, plan, rasters),
    paintHeatMapOverlay,
    (plan) => ({ ...plan, current: heatMapCurrent(plan, state) }),
    // The ring, and the value written right-aligned above the area.
    (plan) =>
      plan.current
        ? [markerBox(plan.current), { x: plan.area.x + plan.area.width - 64, y: plan.area.y - 22, width: 66, height: 20 }]
        : [],
  );
  const describe = () => {
    const pulses = state.track?.t_s.length ?? 0;
    canvas.setAttribute(
      'aria-description',
      `The ${param} surface${state.model ? ` of the model “${state.model.name}”` : ''} over the moment space R, ` +
        `from −1 (blue) to +1 (red)` +
        (pulses ? `, with the ${pulses} pulses of the file on top` : ''),
    );
  };
  return modelTrackHandle(state, layered, describe);
}

export type TimelineData = Omit<TimelineInput, 'playhead_s'>;

export interface TimelineView {
  /** Replace some of the data (the rest stays). */
  set(data: Partial<TimelineData>): void;
  setPlayhead(t_s: number | null): void;
  readonly plan: TimelinePlan | null;
  drawNow(): void;
}

export interface TimelineOptions {
  /** Called with the time under a click or Arrow key, for seeking. */
  onSeek?: (t_s: number) => void;
}

/** Seconds the Left/Right arrow keys move the playhead (Shift: ten times as far). */
export const KEY_SEEK_S = 0.5;

export function mountTimeline(canvas: HTMLCanvasElement, options: TimelineOptions = {}): TimelineView {
  const state: TimelineInput = {
    duration_s: 0,
    peaks: null,
    segments: null,
    closures: null,
    curves: null,
    playhead_s: null,
  };
  let shownPx: number | null | undefined;
  const layered = new LayeredCanvas(
    canvas,
    (w, h) => timelinePlan(state, w, h),
    paintTimelineStatic,
    paintTimelineOverlay,
    (plan) => ({ ...plan, playheadX: timelinePlayheadX(plan.time, state.playhead_s) }),
    // The playhead: a 1.5 px line across the area.
    (plan) =>
      plan.playheadX === null
        ? []
        : [{ x: Math.round(plan.playheadX) - 2, y: plan.area.y - 2, width: 5, height: plan.area.height + 4 }],
  );
  canvas.addEventListener('click', (e) => {
    const plan = layered.plan;
    if (!plan || !options.onSeek || !(state.duration_s > 0)) return;
    const r = canvas.getBoundingClientRect();
    options.onSeek(timelineXToTime(plan.time, e.clientX - r.left));
  });
  canvas.addEventListener('keydown', (e) => {
    if (!options.onSeek || !(state.duration_s > 0)) return;
    const step = (e.shiftKey ? 10 : 1) * KEY_SEEK_S;
    const now = state.playhead_s ?? 0;
    let to: number | null = null;
    if (e.key === 'ArrowLeft') to = now - step;
    else if (e.key === 'ArrowRight') to = now + step;
    else if (e.key === 'Home') to = 0;
    else if (e.key === 'End') to = state.duration_s;
    if (to === null) return;
    e.preventDefault();
    options.onSeek(Math.min(state.duration_s, Math.max(0, to)));
  });
  const describe = () => {
    const segments = state.segments?.kind.length ?? 0;
    const closures = state.closures?.start_s.length ?? 0;
    canvas.setAttribute(
      'aria-description',
      state.duration_s > 0
        ? `${state.duration_s.toFixed(2)} s: waveform, ${segments} segments, ${closures} closures` +
            (state.curves ? ', and the jaw, flare, edges and corners curves' : '') +
            '. Click or use the arrow keys to seek.'
        : 'Empty until a file is analysed.',
    );
  };
  describe();
  return {
    set(data) {
      Object.assign(state, data);
      shownPx = undefined;
      describe();
      layered.invalidate();
    },
    setPlayhead(t_s) {
      if (t_s === state.playhead_s) return;
      state.playhead_s = t_s;
      // Redrawn when the playhead moves to another device pixel, in the frame being made.
      const plan = layered.plan;
      const x = plan ? timelinePlayheadX(plan.time, t_s) : null;
      const px = x === null ? null : Math.round(x * (window.devicePixelRatio || 1));
      if (px === shownPx) return;
      shownPx = px;
      layered.overlayNow();
    },
    get plan() {
      return layered.plan;
    },
    drawNow: () => layered.drawNow(),
  };
}
