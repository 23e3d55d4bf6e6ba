// The views' raster worker: turns a long track into pixels (shared/track-raster.ts) off the
// page's thread, so the moment plane and heat maps of a 10-minute file never block the page.
// Stateless: each request carries its points and returns its pixels (transferred).

import { rasterizeTrack, type TrackRasterReply, type TrackRasterRequest } from '../shared/track-raster.ts';

declare const self: DedicatedWorkerGlobalScope;

self.onmessage = (event: MessageEvent<TrackRasterRequest>) => {
  const { id, input } = event.data;
  const pixels = rasterizeTrack(input);
  const reply: TrackRasterReply = { id, pixels, width: Math.max(1, Math.floor(input.width)), height: Math.max(1, Math.floor(input.height)) };
  self.postMessage(reply, [pixels.buffer]);
};
