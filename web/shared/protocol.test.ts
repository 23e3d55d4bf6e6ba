import assert from 'node:assert/strict';
import { describe, it } from 'node:test';
import {
  frameIndexAt,
  frameParamsInto,
  mayReadInSlices,
  paramsAt,
  REPLY_TYPE,
  SEGMENT_KINDS,
  segmentCounts,
  readsInSlices,
  segmentSeconds,
  STREAM_MIN_S,
  transferablesOf,
  type AnalysisColumns,
  type TimelineColumns,
} from './protocol.ts';

function columns(): AnalysisColumns {
  return {
    sample_rate_hz: 16_000,
    duration_s: 1,
    pulses: {
      t_s: new Float64Array([0.1]),
      period_s: new Float64Array([0.005]),
      f0_hz: new Float64Array([200]),
      mean_khz: new Float64Array([1.5]),
      variance_khz2: new Float64Array([1.2]),
    },
    segments: {
      start_s: new Float64Array([0, 0.2, 0.7, 0.9]),
      end_s: new Float64Array([0.2, 0.7, 0.9, 1]),
      kind: new Uint8Array([0, 1, 2, 0]),
    },
  };
}

describe('segment kinds', () => {
  it('follow the facade codes 0 silence, 1 voiced, 2 unvoiced', () => {
    assert.deepEqual([...SEGMENT_KINDS], ['silence', 'voiced', 'unvoiced']);
  });

  it('are counted and timed per kind; unknown codes count nowhere', () => {
    assert.deepEqual(segmentCounts(new Uint8Array([0, 1, 2, 0, 9])), { silence: 2, voiced: 1, unvoiced: 1 });
    const s = segmentSeconds(columns().segments);
    assert.ok(Math.abs(s.silence - 0.3) < 1e-12 && Math.abs(s.voiced - 0.5) < 1e-12 && Math.abs(s.unvoiced - 0.2) < 1e-12);
  });
});

describe('transferablesOf', () => {
  it('moves every column of a result, once each', () => {
    const analysis = columns();
    const list = transferablesOf({
      type: 'analysed',
      id: 1,
      analysis,
      source: 'wav-reader',
      wavReaderError: null,
      analysisMs: 1,
    });
    assert.equal(list.length, 8);
    assert.ok(list.includes(analysis.segments.kind.buffer as ArrayBuffer));
  });

  it('moves the audio of a request, and lists a shared buffer once', () => {
    const wav = new ArrayBuffer(8);
    const samples = new Float32Array(4);
    assert.deepEqual(transferablesOf({ type: 'analyze', id: 1, wav, pcm: { samples, sampleRateHz: 8000 } }), [
      wav,
      samples.buffer,
    ]);
    const shared = new ArrayBuffer(16);
    const view = new Float32Array(shared);
    const sameTwice = transferablesOf({ type: 'analyze', id: 2, wav: shared, pcm: { samples: view, sampleRateHz: 8000 } });
    assert.deepEqual(sameTwice, [shared]);
    assert.deepEqual(transferablesOf({ type: 'progress', id: 1, fraction: 0.5 }), []);
    // A Blob travels by reference (structured clone without a copy of its bytes), so it is not listed.
    assert.deepEqual(transferablesOf({ type: 'analyze', id: 3, wav: new Blob([new Uint8Array(4)]), pcm: null }), []);
  });
});

function timeline(fps: number, jaw: number[]): TimelineColumns {
  const n = jaw.length;
  const f32 = (v: number[]) => Float32Array.from(v);
  return {
    fps,
    duration_s: n / fps,
    end_s: n / fps,
    t_s: Float64Array.from({ length: n }, (_, k) => k / fps),
    jaw: f32(jaw),
    flare: f32(jaw.map((j) => -j)),
    edges: f32(jaw.map(() => 0.25)),
    corners: f32(jaw.map(() => -0.5)),
    closure: new Float32Array(n),
    closures: { start_s: new Float64Array(0), end_s: new Float64Array(0), detected: new Uint8Array(0) },
    utterances: { start_s: new Float64Array([0]), end_s: new Float64Array([n / fps]) },
  };
}

describe('frames on screen', () => {
  it('frame k is shown from k/fps up to (k+1)/fps, clamped to the frames that exist', () => {
    const t = timeline(30, [0, 0.1, 0.2, 0.3]);
    assert.equal(frameIndexAt(t, -1), 0);
    assert.equal(frameIndexAt(t, Number.NaN), 0);
    assert.equal(frameIndexAt(t, 0), 0);
    assert.equal(frameIndexAt(t, 1 / 30 - 1e-6), 0);
    // Exactly on a frame boundary (k/fps computed in floating point) is that frame.
    assert.equal(frameIndexAt(t, 1 / 30), 1);
    assert.equal(frameIndexAt(t, 3 / 30), 3);
    assert.equal(frameIndexAt(t, 99), 3);
    for (let k = 0; k < 4; k++) assert.equal(frameIndexAt(t, t.t_s[k]!), k);
  });

  it('params are the held frame, not an interpolation', () => {
    const t = timeline(24, [0, 0.5, 1]);
    const p = paramsAt(t, 1.5 / 24);
    assert.ok(Math.abs(p.jaw - 0.5) < 1e-7 && Math.abs(p.flare + 0.5) < 1e-7);
    assert.equal(p.edges, 0.25);
    assert.equal(p.corners, -0.5);
    assert.deepEqual(paramsAt(timeline(24, []), 1), { jaw: 0, flare: 0, edges: 0, corners: 0 });
  });
});

describe('animation messages', () => {
  it('move every column of an animation once, and nothing of a request without buffers', () => {
    const t = timeline(30, [0, 1]);
    const values = { jaw: new Float32Array(2), flare: new Float32Array(2), edges: new Float32Array(2), corners: new Float32Array(2) };
    const buffers = transferablesOf({
      type: 'animated',
      id: 1,
      timeline: t,
      pulseValues: values,
      modelName: 'm',
      analysis: null,
      source: 'wav-reader',
      wavReaderError: null,
      samples: null,
      readMs: 0,
      analysisMs: 0,
      timelineMs: 0,
    });
    assert.equal(buffers.length, 11 + 4);
    assert.equal(new Set(buffers).size, buffers.length);
    assert.deepEqual(transferablesOf({ type: 'animate', id: 2, model: null, settings: { fps: 24 } }), []);
    const wav = new ArrayBuffer(8);
    assert.deepEqual(
      transferablesOf({ type: 'load', id: 3, wav, pcm: null, model: null, settings: {}, returnSamples: false }),
      [wav],
    );
  });
});

describe('replies', () => {
  it('each request type has its reply type', () => {
    assert.deepEqual(REPLY_TYPE, {
      load: 'animated',
      animate: 'animated',
      analyze: 'analysed',
      'model-view': 'model-view',
      peaks: 'peaks',
      export: 'exported',
      'sprite-sheet': 'sprite-sheet',
    });
  });

  it('frameParamsInto fills the given object and returns it', () => {
    const t = timeline(30, [0, 0.75]);
    const out = { jaw: 9, flare: 9, edges: 9, corners: 9 };
    assert.equal(frameParamsInto(t, 1, out), out);
    assert.deepEqual(out, { jaw: 0.75, flare: -0.75, edges: 0.25, corners: -0.5 });
    assert.deepEqual(frameParamsInto(t, 7, out), { jaw: 0, flare: 0, edges: 0, corners: 0 });
  });
});

describe('mayReadInSlices', () => {
  const header = { channels: 2, sampleRateHz: 44_100, bitsPerSample: 24 };
  const frameBytes = 6;
  it('is true for every file that readsInSlices reads in slices, the header counted as samples', () => {
    for (const s of [STREAM_MIN_S - 1, STREAM_MIN_S + 0.01, 600, 3600]) {
      const frames = Math.round(s * header.sampleRateHz);
      const fileBytes = 44 + frames * frameBytes;
      if (readsInSlices(fileBytes, frames, header.sampleRateHz)) assert.ok(mayReadInSlices(fileBytes, header), `${s} s`);
    }
  });
  it('is false for a file whose bytes cannot hold more than STREAM_MIN_S, and without a header', () => {
    const shortBytes = Math.floor(STREAM_MIN_S * header.sampleRateHz * frameBytes);
    assert.equal(mayReadInSlices(shortBytes, header), false);
    assert.equal(mayReadInSlices(shortBytes * 2, header), true);
    assert.equal(mayReadInSlices(shortBytes * 2, null), false);
    assert.equal(mayReadInSlices(shortBytes * 2, { ...header, channels: 0 }), false);
  });
});
