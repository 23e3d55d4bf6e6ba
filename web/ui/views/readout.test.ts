import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { changedCells, readoutRows, READOUT_SEPARATOR } from './readout.ts';

const TEXT = ['1.234 s', 'jaw 0.512', 'flare 0.100', 'edges 0.020', 'corners 0.000'].join(READOUT_SEPARATOR);

describe('readoutRows', () => {
  it('keeps a text that fits on one line', () => {
    assert.deepEqual(readoutRows(TEXT, 200), [TEXT]);
    assert.deepEqual(readoutRows(TEXT, TEXT.length), [TEXT]);
  });

  it('breaks only after a separator, whose dot stays at the end of its line', () => {
    assert.deepEqual(readoutRows(TEXT, 40), ['1.234 s · jaw 0.512 · flare 0.100 ·', 'edges 0.020 · corners 0.000']);
    assert.deepEqual(readoutRows(TEXT, 24), ['1.234 s · jaw 0.512 ·', 'flare 0.100 ·', 'edges 0.020 ·', 'corners 0.000']);
  });

  it('loses no character, and puts no line past its width but for a hanging separator dot', () => {
    for (const columns of [1, 2, 5, 12, 13, 14, 20, 33, 70]) {
      const rows = readoutRows(TEXT, columns);
      // A line within a field's length holds no separator, so ' ·' at its end is a break.
      const back = rows.map((r) => (r.endsWith(' ·') ? r.slice(0, -2) + READOUT_SEPARATOR : r)).join('');
      assert.equal(back, TEXT, `at ${columns} columns`);
      for (const r of rows) assert.ok(r.length <= columns + (r.endsWith(' ·') ? 2 : 0), `“${r}” past ${columns} columns`);
    }
  });

  it('breaks a field longer than a line where the line ends', () => {
    assert.deepEqual(readoutRows('abcdefgh', 3), ['abc', 'def', 'gh']);
  });
});

describe('changedCells', () => {
  it('lists every cell the first time, then only the cells whose character changed', () => {
    assert.equal(changedCells([], ['1.234 s']).length, 6); // the space needs no drawing
    assert.deepEqual(changedCells(['1.234 s · jaw 0.512'], ['1.250 s · jaw 0.512']), [[0, 3], [0, 4]]);
    assert.deepEqual(changedCells(['a b'], ['a b']), []);
  });

  it('lists the cells a shorter text or fewer rows leave, to be cleared', () => {
    assert.deepEqual(changedCells(['10.0 s'], ['9.0 s']), [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4], [0, 5]]);
    assert.deepEqual(changedCells(['ab', 'c'], ['ab']), [[1, 0]]);
  });
});
