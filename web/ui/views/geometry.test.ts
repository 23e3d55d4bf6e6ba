import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { MARKER_REACH_PX, markerCrossesEdge } from './geometry.ts';

describe('markerCrossesEdge', () => {
  const area = { x: 50, y: 20, width: 200, height: 100 };
  it('is false for a marker wholly inside the area, true when its ring reaches an edge', () => {
    assert.equal(markerCrossesEdge(area, 150, 70), false);
    assert.equal(markerCrossesEdge(area, 50 + MARKER_REACH_PX, 20 + MARKER_REACH_PX), false);
    assert.equal(markerCrossesEdge(area, 50 + MARKER_REACH_PX - 0.5, 70), true); // left
    assert.equal(markerCrossesEdge(area, 150, 20 + MARKER_REACH_PX - 0.5), true); // top
    assert.equal(markerCrossesEdge(area, 250 - MARKER_REACH_PX + 0.5, 70), true); // right
    assert.equal(markerCrossesEdge(area, 150, 120 - MARKER_REACH_PX + 0.5), true); // bottom
    assert.equal(markerCrossesEdge(area, 300, 70), true); // outside
  });
});
