// Track rasters made in the raster worker, kept by key. A painter asks for a raster; the
// first ask starts it in the worker and gets null (the painter leaves the track out), and
// when the pixels arrive every view that asked repaints, now finding them here.

import type { TrackRasterInput, TrackRasterReply, TrackRasterRequest } from '../../shared/track-raster.ts';

/** Rasters kept: the moment plane's and the heat maps' (one shared by the four) of a file, with room for a resize. */
const KEPT = 6;

/** What a painter calls: the finished raster for `key`, or null (then `input` is made in the worker). */
export type TrackRasterSource = (key: string, input: () => TrackRasterInput) => CanvasImageSource | null;

class TrackRasters {
  private worker: Worker | null = null;
  private nextId = 1;
  /** Finished rasters, oldest first. */
  private readonly done = new Map<string, HTMLCanvasElement>();
  /** Rasters being made: their request id and who to tell. */
  private readonly pending = new Map<string, { id: number; waiting: Set<() => void> }>();
  private readonly byId = new Map<number, string>();

  get(key: string, input: () => TrackRasterInput, onReady: () => void): CanvasImageSource | null {
    const hit = this.done.get(key);
    if (hit) {
      this.done.delete(key); // most recently used last
      this.done.set(key, hit);
      return hit;
    }
    const job = this.pending.get(key);
    if (job) {
      job.waiting.add(onReady);
      return null;
    }
    const id = this.nextId++;
    this.pending.set(key, { id, waiting: new Set([onReady]) });
    this.byId.set(id, key);
    const request: TrackRasterRequest = { id, input: input() };
    this.workerNow().postMessage(request);
    return null;
  }

  private workerNow(): Worker {
    if (!this.worker) {
      this.worker = new Worker(new URL('../../worker/raster.worker.ts', import.meta.url), { type: 'module', name: 'raster' });
      this.worker.onmessage = (e: MessageEvent<TrackRasterReply>) => this.finish(e.data);
    }
    return this.worker;
  }

  private finish(reply: TrackRasterReply): void {
    const key = this.byId.get(reply.id);
    this.byId.delete(reply.id);
    if (key === undefined) return;
    const job = this.pending.get(key);
    this.pending.delete(key);
    const layer = document.createElement('canvas');
    layer.width = reply.width;
    layer.height = reply.height;
    layer.getContext('2d')?.putImageData(new ImageData(reply.pixels, reply.width, reply.height), 0, 0);
    this.done.set(key, layer);
    while (this.done.size > KEPT) this.done.delete(this.done.keys().next().value!);
    for (const ready of job?.waiting ?? []) ready();
  }
}

let shared: TrackRasters | null = null;

/** A raster source for one view: `onReady` repaints the view when a raster it asked for is made. */
export function trackRasterSource(onReady: () => void): TrackRasterSource {
  return (key, input) => (shared ??= new TrackRasters()).get(key, input, onReady);
}
