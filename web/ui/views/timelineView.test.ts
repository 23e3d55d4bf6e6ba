import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import {
  CURVE_LINE_PX,
  curveLineWidth,
  decimateCurve,
  timelinePlan,
  timelineTimeToX,
  timelineXToTime,
  waveformPeaks,
  waveformPeaksInSlices,
  type TimelineInput,
} from './timelineView.ts';
import { linearMap } from './geometry.ts';

function input(over: Partial<TimelineInput> = {}): TimelineInput {
  const rate = 1000;
  const samples = new Float32Array(2000); // 2 s: silence, then a 0.5-amplitude square wave
  for (let i = 1000; i < 2000; i++) samples[i] = i % 2 ? 0.5 : -0.5;
  const frames = 60;
  const t = Float64Array.from({ length: frames }, (_, i) => i / 30);
  return {
    duration_s: 2,
    peaks: waveformPeaks(samples, rate, 10),
    segments: { start_s: Float64Array.from([0, 1]), end_s: Float64Array.from([1, 2]), kind: Uint8Array.from([0, 1]) },
    closures: { start_s: [1.5], end_s: [1.6] },
    curves: {
      t_s: t,
      jaw: t.map((x) => (x < 1 ? 0 : 1)),
      flare: t.map(() => -1),
      edges: t.map(() => 0),
      corners: t.map(() => 0.5),
    },
    playhead_s: 0.5,
    ...over,
  };
}

describe('waveformPeaks', () => {
  it('keeps the min and max of each block, the last block shorter', () => {
    const p = waveformPeaks([0, 1, -2, 3, 0.5], 10, 2);
    assert.equal(p.blockS, 0.2);
    assert.deepEqual([...p.min], [0, -2, 0.5]);
    assert.deepEqual([...p.max], [1, 3, 0.5]);
    assert.equal(waveformPeaks([], 10).min.length, 0);
  });

  it('gives the same peaks a slice at a time, yielding between slices', async () => {
    const samples = Float32Array.from({ length: 1003 }, (_, i) => Math.sin(i * 0.37) * (i % 11));
    let yields = 0;
    const sliced = await waveformPeaksInSlices(samples, 100, 10, 64, async () => {
      yields++;
    });
    const whole = waveformPeaks(samples, 100, 10);
    assert.deepEqual(sliced, whole);
    assert.equal(yields, Math.ceil(101 / 6) - 1); // 101 blocks, 6 blocks per slice
  });
});

describe('time mapping', () => {
  it('x → time and back are inverse inside the area and clamp outside', () => {
    const plan = timelinePlan(input(), 500, 200);
    const layout = plan.time;
    for (const t of [0, 0.25, 1, 1.999, 2]) {
      assert.ok(Math.abs(timelineXToTime(layout, timelineTimeToX(layout, t)) - t) < 1e-9);
    }
    assert.equal(timelineXToTime(layout, -50), 0);
    assert.equal(timelineXToTime(layout, 5000), 2);
    assert.equal(timelineXToTime({ x: 0, width: 0, start_s: 0, end_s: 2 }, 10), 0);
  });
});

describe('timelinePlan', () => {
  it('draws a flat line for silence and a full envelope for sound', () => {
    const plan = timelinePlan(input(), 500, 200);
    const c = plan.waveform.columns;
    const cols = c.length / 3;
    assert.equal(cols, Math.floor(plan.area.width));
    const heightAt = (k: number) => c[3 * k + 2]! - c[3 * k + 1]!;
    assert.ok(heightAt(10) <= 1.0001);
    assert.ok(heightAt(cols - 10) > plan.waveform.rect.height * 0.9);
  });

  it('places segments, closures and the playhead on the time axis', () => {
    const plan = timelinePlan(input(), 500, 200);
    assert.deepEqual(
      plan.segments.map((s) => s.kind),
      ['silence', 'voiced'],
    );
    const mid = timelineTimeToX(plan.time, 1);
    assert.ok(Math.abs(plan.segments[1]!.x - mid) < 1e-9);
    assert.ok(Math.abs(plan.closures[0]!.x - timelineTimeToX(plan.time, 1.5)) < 1e-9);
    assert.ok(Math.abs(plan.playheadX! - timelineTimeToX(plan.time, 0.5)) < 1e-9);
    assert.equal(timelinePlan(input({ playhead_s: null }), 500, 200).playheadX, null);
    assert.equal(timelinePlan(input({ playhead_s: 9 }), 500, 200).playheadX, plan.area.x + plan.area.width);
  });

  it('draws the four curves in the curves lane with -1 at the bottom and +1 at the top', () => {
    const plan = timelinePlan(input(), 500, 200);
    assert.deepEqual(
      plan.curves.map((c) => c.name),
      ['jaw', 'flare', 'edges', 'corners'],
    );
    const flare = plan.curves[1]!.points;
    const jaw = plan.curves[0]!.points;
    const r = plan.curvesRect;
    for (let i = 1; i < flare.length; i += 2) assert.ok(flare[i]! > r.y + r.height * 0.9);
    assert.ok(jaw[jaw.length - 1]! < r.y + r.height * 0.1);
    assert.ok(plan.zeroY > r.y && plan.zeroY < r.y + r.height);
    assert.ok(r.y > plan.segmentBand.y + plan.segmentBand.height);
  });

  it('survives empty input', () => {
    const plan = timelinePlan(
      { duration_s: 0, peaks: null, segments: null, closures: null, curves: null, playhead_s: null },
      300,
      100,
    );
    assert.equal(plan.curves.length, 0);
    assert.equal(plan.waveform.columns.length, 0);
  });
});

describe('decimateCurve', () => {
  it('keeps each column’s extremes in time order and drops NaN', () => {
    const t = [0, 0.1, 0.2, 0.3, 1.0, 1.1];
    const v = [0, 5, -5, NaN, 2, 2];
    const out = decimateCurve(t, v, (x) => x * 1, (y) => y);
    // column 0: max 5 at i=1 comes before min -5 at i=2; column 1: one point.
    assert.deepEqual([...out], [0.5, 5, 0.5, -5, 1.5, 2]);
  });

  it('grows past its first buffer and matches a plain per-column scan', () => {
    const n = 50_000; // more frames than the first 4096-number buffer holds columns for
    const t = Float64Array.from({ length: n }, (_, i) => i);
    const v = Float64Array.from(t, (x) => Math.sin(x * 0.07) * Math.cos(x * 0.003));
    const toX = (x: number) => x / 10; // 10 frames per column
    const out = decimateCurve(t, v, toX, (y) => -y);
    const expected: number[] = [];
    for (let c = 0; c < n / 10; c++) {
      const col = [...v.subarray(10 * c, 10 * c + 10)];
      const lo = Math.min(...col);
      const hi = Math.max(...col);
      const [a, b] = col.indexOf(lo) <= col.indexOf(hi) ? [lo, hi] : [hi, lo];
      expected.push(c + 0.5, -a);
      if (b !== a) expected.push(c + 0.5, -b);
    }
    assert.deepEqual([...out], [...Float32Array.from(expected)]);
  });
});

describe('decimateCurve with a LinearMap', () => {
  it('gives the same points inlined as through the function', () => {
    const t = Float64Array.from({ length: 5000 }, (_, i) => i / 60);
    const v = t.map((x) => Math.sin(x * 3) + 0.3 * Math.sin(x * 17));
    const toX = linearMap({ min: 0, max: 5000 / 60 }, 64, 64 + 737);
    const toY = linearMap({ min: -1, max: 1 }, 180, 20);
    assert.deepEqual([...decimateCurve(t, v, toX, toY)], [...decimateCurve(t, v, (x) => toX(x), toY)]);
  });
});

describe('curve stroke width', () => {
  it('is a hairline only for a curve with more points than pixel columns', () => {
    assert.equal(curveLineWidth(new Float32Array(2 * 100), 100), CURVE_LINE_PX);
    assert.equal(curveLineWidth(new Float32Array(2 * 101), 100), 1);
    const short = timelinePlan(input(), 500, 200);
    assert.ok(short.curves.every((c) => c.lineWidth === CURVE_LINE_PX));
    // 10 minutes at 60 fps on a 500-pixel timeline: decimated to each column's extremes.
    const frames = 36_000;
    const t = Float64Array.from({ length: frames }, (_, i) => i / 60);
    const wobble = t.map((x) => Math.sin(x * 9));
    const long = timelinePlan(
      input({ duration_s: 600, curves: { t_s: t, jaw: wobble, flare: wobble, edges: wobble, corners: wobble } }),
      500,
      200,
    );
    assert.ok(long.curves.every((c) => c.lineWidth === 1 && c.points.length / 2 <= 2 * long.area.width + 2));
  });
});
