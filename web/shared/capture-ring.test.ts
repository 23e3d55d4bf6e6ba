import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import { CaptureRing, QUANTUM_FRAMES, type CaptureBlock, type CapturePort } from './capture-ring.ts';

/** A reader that keeps what it gets; `hold` buffers are kept before any is given back. */
function reader() {
  const got: { startFrame: number; frames: number; enteredAt_s: number; samples: number[]; buffer: Float32Array }[] = [];
  const stats: unknown[] = [];
  const port: CapturePort = {
    postMessage(m: unknown) {
      const b = m as CaptureBlock | { type: 'stats' };
      if (b.type === 'samples') {
        got.push({
          startFrame: b.startFrame,
          frames: b.frames,
          enteredAt_s: b.enteredAt_s,
          samples: [...b.samples.subarray(0, b.frames)],
          buffer: b.samples,
        });
      } else stats.push({ ...b });
    },
  };
  return { port, got, stats };
}

const options = { ringQuanta: 8, poolBlocks: 4, blockQuanta: 1, sampleRateHz: 48_000, statsEveryQuanta: 1000 };

function quantum(start: number, channels = 1): Float32Array[] {
  return Array.from({ length: channels }, (_, c) => Float32Array.from({ length: QUANTUM_FRAMES }, (_, i) => start + i + c * 0.5));
}

describe('CaptureRing', () => {
  it('forwards every sample in order when the reader keeps up, and mixes channels to mono', () => {
    const r = reader();
    const ring = new CaptureRing(r.port, options);
    for (let q = 0; q < 20; q++) {
      ring.process(quantum(q * QUANTUM_FRAMES, 2), q * QUANTUM_FRAMES, q * 0.01);
      const last = r.got[r.got.length - 1]!;
      ring.giveBack(last.buffer);
    }
    assert.equal(r.got.length, 20);
    const all = r.got.flatMap((g) => g.samples);
    assert.deepEqual(all, Array.from({ length: 20 * QUANTUM_FRAMES }, (_, i) => i + 0.25));
    assert.equal(ring.counters.droppedQuanta, 0);
    assert.equal(r.got[5]!.startFrame, 5 * QUANTUM_FRAMES);
    assert.equal(r.got[5]!.enteredAt_s, 0.05);
  });

  it('holds blocks while the pool is empty and sends them, stamped with their own entry time, when buffers come back', () => {
    const r = reader();
    const ring = new CaptureRing(r.port, options);
    for (let q = 0; q < 6; q++) ring.process(quantum(q * QUANTUM_FRAMES), q * QUANTUM_FRAMES, q * 0.01);
    assert.equal(r.got.length, 4, 'only the pool size can be in flight');
    ring.giveBack(r.got[0]!.buffer);
    assert.equal(r.got.length, 5);
    assert.equal(r.got[4]!.startFrame, 4 * QUANTUM_FRAMES);
    assert.ok(Math.abs(r.got[4]!.enteredAt_s - (0.05 - QUANTUM_FRAMES / 48_000)) < 1e-12);
    assert.equal(ring.counters.droppedQuanta, 0);
  });

  it('after a stall, sends the whole backlog in as few blocks as the buffers hold, in order and stamped', () => {
    const r = reader();
    const ring = new CaptureRing(r.port, { ...options, ringQuanta: 64, poolBlocks: 2, blockQuanta: 4 });
    for (let q = 0; q < 12; q++) ring.process(quantum(q * QUANTUM_FRAMES), q * QUANTUM_FRAMES, q * 0.01);
    // A reader keeping up gets one quantum per block; stalled, the pool (2) runs dry.
    assert.deepEqual(r.got.map((g) => g.frames), [QUANTUM_FRAMES, QUANTUM_FRAMES]);
    assert.equal(ring.counters.backlogQuanta, 10);
    assert.equal(ring.counters.maxBacklogQuanta, 10);
    ring.giveBack(r.got[0]!.buffer);
    ring.giveBack(r.got[1]!.buffer);
    assert.deepEqual(r.got.map((g) => g.frames / QUANTUM_FRAMES), [1, 1, 4, 4]);
    assert.equal(r.got[2]!.startFrame, 2 * QUANTUM_FRAMES);
    // The block's last quantum (5) entered at 0.05 s: 6 quanta before the newest (11, at 0.11 s).
    assert.ok(Math.abs(r.got[2]!.enteredAt_s - (0.11 - (6 * QUANTUM_FRAMES) / 48_000)) < 1e-12);
    ring.giveBack(r.got[2]!.buffer);
    ring.giveBack(r.got[3]!.buffer);
    assert.deepEqual(r.got.map((g) => g.frames / QUANTUM_FRAMES), [1, 1, 4, 4, 2]);
    assert.ok(Math.abs(r.got[4]!.enteredAt_s - 0.11) < 1e-12);
    assert.equal(ring.counters.backlogQuanta, 0);
    const all = r.got.flatMap((g) => g.samples);
    assert.deepEqual(all, Array.from({ length: 12 * QUANTUM_FRAMES }, (_, i) => i));
    assert.equal(ring.counters.droppedQuanta, 0);
  });

  it('copies a backlog that wraps around the end of the ring in order', () => {
    const r = reader();
    const ring = new CaptureRing(r.port, { ...options, ringQuanta: 6, poolBlocks: 1, blockQuanta: 4 });
    let q = 0;
    const step = () => {
      ring.process(quantum(q * QUANTUM_FRAMES), q * QUANTUM_FRAMES, q * 0.01);
      q++;
    };
    // Quantum 0 out at once; 1..4 wait, then 5..7 (ring slots 5, 0, 1) after the buffer comes back.
    for (let k = 0; k < 5; k++) step();
    ring.giveBack(r.got[0]!.buffer);
    for (let k = 0; k < 3; k++) step();
    ring.giveBack(r.got[1]!.buffer);
    assert.deepEqual(r.got.map((g) => g.frames / QUANTUM_FRAMES), [1, 4, 3]);
    assert.deepEqual(r.got[2]!.samples, Array.from({ length: 3 * QUANTUM_FRAMES }, (_, i) => 5 * QUANTUM_FRAMES + i));
    assert.equal(ring.counters.droppedQuanta, 0);
  });

  it('counts overwritten and skipped quanta as dropped', () => {
    const r = reader();
    const ring = new CaptureRing(r.port, options);
    for (let q = 0; q < 14; q++) ring.process(quantum(q * QUANTUM_FRAMES), q * QUANTUM_FRAMES, 0);
    // 4 in flight, 8 in the ring: 14 - 12 overwritten.
    assert.equal(ring.counters.droppedQuanta, 2);
    assert.equal(ring.counters.overwrittenQuanta, 2);
    for (const g of r.got.slice()) ring.giveBack(g.buffer);
    assert.equal(r.got[4]!.startFrame, 6 * QUANTUM_FRAMES, 'the oldest held quanta were the ones lost');
    ring.process(quantum(0), 20 * QUANTUM_FRAMES, 0);
    assert.equal(ring.counters.droppedQuanta, 2 + 6, 'a jump of the frame counter is counted');
    assert.equal(ring.counters.skippedQuanta, 6);
    ring.giveBack(new Float32Array(3));
    assert.equal(ring.freeBuffers <= options.poolBlocks, true, 'a foreign buffer is not taken into the pool');
  });

  it('costs well under 0.1 ms per quantum (figure printed, not asserted)', () => {
    const input = quantum(0);
    const buffers: Float32Array[] = [];
    const capture: CapturePort = {
      postMessage(m: unknown) {
        const b = m as CaptureBlock;
        if (b.type === 'samples') buffers.push(b.samples);
      },
    };
    const timed = new CaptureRing(capture, { ...options, ringQuanta: 3750, poolBlocks: 32, blockQuanta: 32 });
    const n = 200_000;
    const t0 = performance.now();
    for (let q = 0; q < n; q++) {
      timed.process(input, q * QUANTUM_FRAMES, 0);
      timed.giveBack(buffers.pop()!);
    }
    const us = ((performance.now() - t0) / n) * 1000;
    console.log(`capture worklet: ${us.toFixed(2)} µs per 128-frame quantum (process + hand-over, Node ${process.version})`);
    assert.equal(timed.counters.droppedQuanta, 0);
  });
});
