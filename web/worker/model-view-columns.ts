// The views' data of a model (protocol.ts ModelViewColumns) read from the facade's ModelView,
// for any worker that serves the moment plane and the heat maps.

import type { ModelView } from '../pkg/lipsurf_wasm.js';
import type { ModelViewColumns } from '../shared/protocol.ts';

export function modelViewColumns(v: ModelView, nx: number, ny: number): ModelViewColumns {
  return {
    name: v.name,
    soundIds: v.sound_ids(),
    soundCenters: v.sound_centers(),
    soundSpreads: v.sound_spreads(),
    soundValues: v.sound_values(),
    clusterPoints: v.cluster_points(),
    clusterPointSounds: v.cluster_point_sounds(),
    vertices: v.vertices(),
    vertexIsData: v.vertex_is_data(),
    triangles: v.triangles(),
    rect: v.rect(),
    grid: { nx, ny, planes: v.grid(nx, ny) },
  };
}
