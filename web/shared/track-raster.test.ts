import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { MAX_LINE_STEPS, rasterizeTrack, rgbaOf, type Rgba, type TrackRasterInput } from './track-raster.ts';

/** The definition, pixel by pixel with byte writes: lines (a pixel per step), then discs. */
function naive(input: TrackRasterInput): Uint8ClampedArray {
  const { width, height, transform: t } = input;
  const px = new Uint8ClampedArray(4 * width * height);
  const put = (x: number, y: number, c: Rgba) => {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    for (let k = 0; k < 4; k++) px[4 * (y * width + x) + k] = c[k]!;
  };
  const X = (i: number) => t.a * input.points[2 * i]! + t.e;
  const Y = (i: number) => t.d * input.points[2 * i + 1]! + t.f;
  const n = input.points.length / 2;
  for (let i = 1; i < n; i++) {
    if (input.runStarts.includes(i)) continue;
    const [x0, y0, x1, y1] = [X(i - 1), Y(i - 1), X(i), Y(i)];
    if (![x0, y0, x1, y1].every(Number.isFinite)) continue;
    const steps = Math.min(MAX_LINE_STEPS, Math.ceil(Math.max(Math.abs(x1 - x0), Math.abs(y1 - y0))));
    for (let s = 0; s <= steps; s++) {
      const f = steps === 0 ? 0 : s / steps;
      put(Math.floor(x0 + (x1 - x0) * f), Math.floor(y0 + (y1 - y0) * f), input.line);
    }
  }
  const r = Math.max(1, input.radius * t.a);
  for (let i = 0; i < n; i++) {
    if (!(Number.isFinite(X(i)) && Number.isFinite(Y(i)))) continue;
    for (let oy = -Math.ceil(r); oy <= Math.ceil(r); oy++) {
      for (let ox = -Math.ceil(r); ox <= Math.ceil(r); ox++) {
        if (ox * ox + oy * oy <= r * r) put(Math.floor(X(i)) + ox, Math.floor(Y(i)) + oy, input.dot);
      }
    }
  }
  return px;
}

/** A deterministic pseudo-random track wandering over (and past) a w × h box. */
function wander(n: number, w: number, h: number, seed: number): Float32Array {
  let s = seed >>> 0;
  const rand = () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32);
  const pts = new Float32Array(2 * n);
  let x = w / 2;
  let y = h / 2;
  for (let i = 0; i < n; i++) {
    x += (rand() - 0.5) * 30;
    y += (rand() - 0.5) * 30;
    if (rand() < 0.01) x = -50 + rand() * (w + 100); // now and then a jump, maybe off the box
    pts[2 * i] = x;
    pts[2 * i + 1] = y;
  }
  return pts;
}

describe('rasterizeTrack', () => {
  const line: Rgba = [200, 60, 20, 255];
  const dot: Rgba = [120, 20, 10, 153];

  it('matches the pixel-by-pixel definition on random tracks, runs, gaps and scales', () => {
    for (const [seed, scale] of [
      [1, 1],
      [2, 2],
      [3, 1.5],
    ] as const) {
      const points = wander(600, 160, 90, seed);
      points[2 * 37] = NaN; // a pulse the model could not place
      points[2 * 300 + 1] = Infinity;
      const input: TrackRasterInput = {
        points,
        runStarts: [0, 50, 51, 420],
        transform: { a: scale, d: scale, e: 3, f: -2 },
        width: Math.round(160 * scale),
        height: Math.round(90 * scale),
        line,
        dot,
        radius: 1.6,
      };
      assert.deepEqual(rasterizeTrack(input), naive(input), `seed ${seed}, scale ${scale}`);
    }
  });

  it('joins only within runs and leaves the rest transparent', () => {
    const input: TrackRasterInput = {
      points: Float32Array.from([1, 1, 9, 1, 1, 5, 9, 5]),
      runStarts: [0, 2],
      transform: { a: 1, d: 1, e: 0, f: 0 },
      width: 12,
      height: 8,
      line,
      dot,
      radius: 0.5,
    };
    const px = rasterizeTrack(input);
    const at = (x: number, y: number) => [...px.subarray(4 * (y * 12 + x), 4 * (y * 12 + x) + 4)];
    assert.deepEqual(at(5, 1), [...line]); // on the first run's line
    assert.deepEqual(at(5, 3), [0, 0, 0, 0]); // between the runs: not joined
    assert.deepEqual(at(1, 1), [...dot]); // the dot is over the line
    assert.deepEqual(at(11, 7), [0, 0, 0, 0]);
    assert.equal(px.length, 4 * 12 * 8);
  });

  it('bounds a wild segment to MAX_LINE_STEPS pixels and an empty track to nothing', () => {
    const wild: TrackRasterInput = {
      points: Float32Array.from([0, 0, 1e9, 1e9]),
      runStarts: [0],
      transform: { a: 1, d: 1, e: 0, f: 0 },
      width: 64,
      height: 64,
      line,
      dot,
      radius: 1,
    };
    assert.deepEqual(rasterizeTrack(wild), naive(wild));
    const empty = rasterizeTrack({ ...wild, points: new Float32Array(0), runStarts: [] });
    assert.ok(empty.every((v) => v === 0));
  });
});

describe('rgbaOf', () => {
  it('reads hex, rgb() and rgba() and falls back to opaque black', () => {
    assert.deepEqual(rgbaOf('#ff8000'), [255, 128, 0, 255]);
    assert.deepEqual(rgbaOf('rgb(1, 2, 3)'), [1, 2, 3, 255]);
    assert.deepEqual(rgbaOf('rgba(0, 0, 0, 0.45)'), [0, 0, 0, 115]);
    assert.deepEqual(rgbaOf('tomato'), [0, 0, 0, 255]);
  });
});
