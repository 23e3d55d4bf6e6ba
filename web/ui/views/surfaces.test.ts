import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { HEAT_NAN, heatColor } from './colors.ts';
import { smallModel, smallTrack } from './fixture.test-support.ts';
import { gridImage, heatMapPlan, surfaceTitle } from './surfaces.ts';

describe('heatColor', () => {
  it('is blue below zero, near white at zero, red above, clamped, grey for NaN', () => {
    const [r0, g0, b0] = heatColor(0);
    assert.ok(r0 > 240 && g0 > 240 && b0 > 240);
    const lo = heatColor(-1);
    const hi = heatColor(1);
    assert.ok(lo[2] > lo[0]);
    assert.ok(hi[0] > hi[2]);
    assert.deepEqual(heatColor(-7), lo);
    assert.deepEqual(heatColor(7), hi);
    assert.deepEqual(heatColor(Number.NaN), HEAT_NAN);
  });

  it('reads its sign by hue and its magnitude by darkness', () => {
    let previous = Infinity;
    for (let m = 0; m <= 1.0001; m += 0.05) {
      const [r, g, b] = heatColor(m);
      const [r2, g2, b2] = heatColor(-m);
      if (m > 0.01) assert.ok(r > b && b2 > r2, `hue at ±${m}`);
      const light = Math.max(r + g + b, r2 + g2 + b2);
      assert.ok(light <= previous, `darkness at ±${m}`);
      previous = Math.min(r + g + b, r2 + g2 + b2) + 60;
    }
  });
});

describe('gridImage', () => {
  it('puts the highest-variance row first and keeps the mean running right', () => {
    const m = smallModel();
    const { nx, ny, planes } = m.grid;
    const flare = gridImage(planes, nx, ny, 1); // flare = iy: top row is iy = 1 → value 1
    assert.deepEqual([...flare.slice(0, 3)], [...heatColor(1)]);
    assert.deepEqual([...flare.slice(4 * nx, 4 * nx + 3)], [...heatColor(0)]);
    const jaw = gridImage(planes, nx, ny, 0); // jaw = ix / 3
    assert.deepEqual([...jaw.slice(4 * 3, 4 * 3 + 3)], [...heatColor(1)]);
    assert.deepEqual([...jaw.slice(0, 3)], [...heatColor(0)]);
    assert.ok(jaw.every((v, i) => i % 4 !== 3 || v === 255));
  });
});

describe('heatMapPlan', () => {
  const model = smallModel();

  it('names the surface and fills exactly R', () => {
    const p = heatMapPlan({ model, track: null, param: 'edges', current_s: null }, 300, 200);
    assert.equal(p.title, 'Edges surface');
    assert.equal(surfaceTitle('corners'), 'Corners surface');
    assert.equal(p.image!.nx, 4);
    assert.deepEqual([...p.image!.rgba.slice(0, 3)], [...heatColor(-1)]);
    assert.ok(p.colorBar.rect.x > p.area.x + p.area.width);
    assert.equal(p.colorBar.ticks.length, 5);
    // +1 at the top of the bar.
    assert.equal(p.colorBar.ticks[4]!.px, p.colorBar.rect.y);
  });

  it('clamps the track into R, as the surfaces read it, and marks the current pulse value', () => {
    const track = smallTrack([0.5, 0.5, 1.5, 2.5, 1.5, 0.5]);
    const p = heatMapPlan({ model, track, param: 'flare', current_s: 0.111 }, 300, 200);
    assert.equal(p.track.length, 6);
    assert.equal(p.track[0], p.area.x); // mean 0.5 → left edge of R
    assert.equal(p.track[3], p.area.y); // variance 2.5 → top edge
    assert.ok(p.current);
    assert.ok(Math.abs(p.current!.value - -0.2) < 1e-6); // pulse 2's flare value
  });

  it('shares one placing of a track among the heat maps of the same size, and places a new track anew', () => {
    const track = smallTrack([0.5, 0.5, 1.5, 2.5, 1.5, 0.5]);
    const jaw = heatMapPlan({ model, track, param: 'jaw', current_s: null }, 300, 200);
    const flare = heatMapPlan({ model, track, param: 'flare', current_s: null }, 300, 200);
    assert.equal(flare.track, jaw.track);
    assert.equal(flare.trackKey, jaw.trackKey);
    const wider = heatMapPlan({ model, track, param: 'jaw', current_s: null }, 400, 200);
    assert.notEqual(wider.trackKey, jaw.trackKey);
    const other = smallTrack([0.5, 0.5, 1.5, 2.5, 1.5, 0.5]);
    const again = heatMapPlan({ model, track: other, param: 'jaw', current_s: null }, 300, 200);
    assert.notEqual(again.trackKey, jaw.trackKey);
    assert.deepEqual([...again.track], [...jaw.track]);
  });

  it('has no image without a model', () => {
    const p = heatMapPlan({ model: null, track: null, param: 'jaw', current_s: null }, 300, 200);
    assert.equal(p.image, null);
  });
});
