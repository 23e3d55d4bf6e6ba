import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { niceTicks, tickLabel } from './plot.ts';

describe('niceTicks', () => {
  it('steps by 1, 2 or 5 times a power of ten and stays inside the range', () => {
    assert.deepEqual(niceTicks(0, 10, 5), [0, 2, 4, 6, 8, 10]);
    assert.deepEqual(niceTicks(1.13, 2.27, 5), [1.2, 1.4, 1.6, 1.8, 2, 2.2]);
    assert.deepEqual(niceTicks(0.86, 1.64, 5), [1, 1.2, 1.4, 1.6]);
    for (const [min, max] of [
      [0.001, 0.0042],
      [-3, 7],
      [1e3, 9.9e3],
      [0.9, 1.6],
    ] as const) {
      const ticks = niceTicks(min, max, 5);
      assert.ok(ticks.length >= 2 && ticks.length <= 11, `${min}..${max}: ${ticks}`);
      assert.ok(ticks.every((t) => t >= min - 1e-12 && t <= max + 1e-12), `${ticks} outside ${min}..${max}`);
      const step = ticks[1]! - ticks[0]!;
      const mantissa = step / 10 ** Math.floor(Math.log10(step));
      assert.ok([1, 2, 5].some((m) => Math.abs(mantissa - m) < 1e-9), `step ${step}`);
    }
  });

  it('gives no ticks for an empty, inverted or non-finite range', () => {
    assert.deepEqual(niceTicks(1, 1), []);
    assert.deepEqual(niceTicks(2, 1), []);
    assert.deepEqual(niceTicks(Number.NaN, 1), []);
    assert.deepEqual(niceTicks(0, Number.POSITIVE_INFINITY), []);
  });

  it('has no binary noise in the values', () => {
    assert.deepEqual(niceTicks(0.1, 0.7, 6), [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]);
  });
});

describe('tickLabel', () => {
  it('shows as many decimals as the step needs', () => {
    assert.equal(tickLabel(2, 1), '2');
    assert.equal(tickLabel(1.2, 0.2), '1.2');
    assert.equal(tickLabel(1.25, 0.05), '1.25');
    assert.equal(tickLabel(1500, 500), '1500');
  });
});
