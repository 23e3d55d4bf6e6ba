import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { changedCells, readoutLayout, READOUT_SEPARATOR } from './readout.ts';

const TEXT = ['1.234 s', 'jaw 0.512', 'flare 0.100', 'edges 0.020', 'corners 0.000'].join(READOUT_SEPARATOR);

/** The layout's text row by row, as it would be seen. */
function rows(text: string, columns: number): string[] {
  const l = readoutLayout(text, columns);
  const out = Array.from({ length: l.rows }, () => [] as string[]);
  for (let i = 0; i < text.length; i++) out[l.row[i]!]![l.column[i]!] = text[i]!;
  return out.map((r) => Array.from(r, (c) => c ?? ' ').join('').trimEnd());
}

describe('readoutLayout', () => {
  it('keeps a text that fits on one line, one cell per character', () => {
    const l = readoutLayout(TEXT, 200);
    assert.equal(l.rows, 1);
    assert.equal(l.columns, TEXT.length);
    assert.deepEqual([...l.column], [...TEXT].map((_, i) => i));
  });

  it('breaks only after a separator, which stays at the end of its line', () => {
    assert.deepEqual(rows(TEXT, 40), ['1.234 s · jaw 0.512 · flare 0.100 ·', 'edges 0.020 · corners 0.000']);
    assert.deepEqual(rows(TEXT, 24), ['1.234 s · jaw 0.512 ·', 'flare 0.100 ·', 'edges 0.020 ·', 'corners 0.000']);
  });

  it('never puts two characters in one cell, nor a line past its width but for a hanging space', () => {
    for (const columns of [1, 5, 13, 14, 20, 33, 70]) {
      const l = readoutLayout(TEXT, columns);
      const seen = new Set<number>();
      for (let i = 0; i < TEXT.length; i++) {
        const key = l.row[i]! * 1000 + l.column[i]!;
        assert.ok(!seen.has(key), `two characters in one cell at ${columns} columns`);
        seen.add(key);
        if (TEXT[i] !== ' ') assert.ok(l.column[i]! < columns, `“${TEXT[i]}” past the line at ${columns} columns`);
      }
    }
  });

  it('breaks a field longer than a line where the line ends', () => {
    assert.deepEqual(rows('abcdefgh', 3), ['abc', 'def', 'gh']);
  });
});

describe('changedCells', () => {
  it('draws everything the first time, then only the cells whose character changed', () => {
    const a = readoutLayout('1.234 s · jaw 0.512', 80);
    assert.equal(changedCells(null, a).draw.length, a.text.length);
    const b = readoutLayout('1.250 s · jaw 0.512', 80);
    const { draw, clear } = changedCells(a, b);
    assert.deepEqual(draw, [3, 4]);
    assert.deepEqual(clear, []);
  });

  it('clears the cells a shorter text leaves, and follows a new line break', () => {
    const a = readoutLayout('10.000 s · jaw 1.000', 80);
    const b = readoutLayout('9.000 s · jaw 1.000', 80);
    const { draw, clear } = changedCells(a, b);
    // Everything after the shortened time moved one cell left; its old last cell is cleared.
    assert.ok(draw.length > 0 && draw.every((i) => i < b.text.length));
    assert.deepEqual(clear, [{ column: a.text.length - 1, row: 0 }]);
    const same = changedCells(b, readoutLayout(b.text, 80));
    assert.deepEqual(same, { draw: [], clear: [] });
  });
});
