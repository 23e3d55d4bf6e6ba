// The capture worklet's buffering, kept free of worklet globals so it can be tested and timed
// in Node.
//
// Each render quantum is mixed to mono into a preallocated ring. Samples leave the ring in
// buffers from a fixed pool: a buffer is transferred to the reader with its message and the
// reader transfers it back when done, so process() never allocates sample storage. A message
// carries everything waiting in the ring, up to one buffer: one quantum while the reader keeps
// up (the lowest latency), the whole backlog in a few messages after the reader stalled and
// the pool ran dry (so it catches up in a few wake-ups, not hundreds). Only when the reader
// stalls longer than the ring holds are the oldest quanta overwritten, counted as dropped;
// quanta the audio thread itself skipped (a gap in the frame counter) count too.

/** Frames in one render quantum (Web Audio fixes it at 128). */
export const QUANTUM_FRAMES = 128;

/** A block of captured samples on its way to the reader (the object itself is reused). */
export interface CaptureBlock {
  type: 'samples';
  /**
   * Mono samples in `samples[0..frames)`; the buffer (always the pool's full size) is
   * transferred and must be sent back with a 'return' message.
   */
  samples: Float32Array;
  /** Samples of this block: a whole number of quanta, at most the buffer's length. */
  frames: number;
  /** Stream frame index of samples[0] (0 = the first frame captured). */
  startFrame: number;
  /**
   * AudioContext time (s) at which the block's last quantum entered the worklet (the
   * `currentTime` of that process() call): the start of the latency measurement.
   */
  enteredAt_s: number;
  sampleRateHz: number;
}

export interface CaptureStats {
  type: 'stats';
  /** Quanta processed. */
  quanta: number;
  /** Quanta lost: overwritten + skipped. */
  droppedQuanta: number;
  /** Quanta overwritten in the ring before the reader took them (the reader fell behind). */
  overwrittenQuanta: number;
  /** Quanta the audio thread never delivered (a gap in its frame counter: it missed its deadline). */
  skippedQuanta: number;
  /** Blocks handed to the reader. */
  blocksSent: number;
  /** Quanta waiting in the ring for a free buffer now, and at most so far (how close it came to overwriting). */
  backlogQuanta: number;
  maxBacklogQuanta: number;
  /** Quanta the ring holds. */
  ringQuanta: number;
}

/**
 * The reader's half: gives buffers back to the pool, several per message (every message is
 * work for the audio thread between two quanta, so the reader batches them).
 */
export interface CaptureReturn {
  type: 'return';
  buffers: Float32Array[];
}

export type FromCapture = CaptureBlock | CaptureStats;

export interface CapturePort {
  postMessage(message: unknown, transfer?: ArrayBuffer[]): void;
}

/** How many quanta the ring holds, buffers in the pool, and quanta one buffer holds. */
export interface CaptureRingOptions {
  ringQuanta: number;
  poolBlocks: number;
  /** The most quanta one message carries (a buffer's size). */
  blockQuanta: number;
  sampleRateHz: number;
  /** Quanta between two stats messages. */
  statsEveryQuanta: number;
}

export class CaptureRing {
  private readonly ring: Float32Array;
  private readonly ringFrames: number;
  private readonly blockFrames: number;
  /** Free buffers of the pool (a stack, filled to `free`). */
  private readonly pool: Float32Array[];
  private free: number;
  /** One reusable message per pool slot's use. */
  private readonly block: CaptureBlock;
  private readonly transfer: ArrayBuffer[] = [new ArrayBuffer(0)];
  private readonly stats: CaptureStats = {
    type: 'stats',
    quanta: 0,
    droppedQuanta: 0,
    overwrittenQuanta: 0,
    skippedQuanta: 0,
    blocksSent: 0,
    backlogQuanta: 0,
    maxBacklogQuanta: 0,
    ringQuanta: 0,
  };
  /** Frames written into the ring, and frames handed to the reader (or dropped). */
  private written = 0;
  private sent = 0;
  private lastFrame = -1;
  private enteredAt_s = 0;

  constructor(
    private readonly port: CapturePort,
    private readonly options: CaptureRingOptions,
  ) {
    const { ringQuanta, poolBlocks, blockQuanta } = options;
    if (!(ringQuanta >= blockQuanta && blockQuanta >= 1 && poolBlocks >= 1)) {
      throw new Error('the capture ring must hold at least one block, and the pool at least one buffer');
    }
    this.ringFrames = ringQuanta * QUANTUM_FRAMES;
    this.blockFrames = blockQuanta * QUANTUM_FRAMES;
    this.ring = new Float32Array(this.ringFrames);
    this.pool = Array.from({ length: poolBlocks }, () => new Float32Array(this.blockFrames));
    this.free = poolBlocks;
    this.stats.ringQuanta = ringQuanta;
    this.block = {
      type: 'samples',
      samples: this.pool[0]!,
      frames: 0,
      startFrame: 0,
      enteredAt_s: 0,
      sampleRateHz: options.sampleRateHz,
    };
  }

  /** Counters so far (for tests; the reader gets them as 'stats' messages). */
  get counters(): Readonly<CaptureStats> {
    return this.stats;
  }

  /** Buffers currently free in the pool. */
  get freeBuffers(): number {
    return this.free;
  }

  /**
   * One render quantum: `channels` are the input's channels (empty when the input has none),
   * `frame` the audio thread's frame counter, `time_s` its clock.
   */
  process(channels: readonly Float32Array[], frame: number, time_s: number): void {
    const stats = this.stats;
    stats.quanta++;
    if (this.lastFrame >= 0 && frame > this.lastFrame + QUANTUM_FRAMES) {
      const skipped = Math.round((frame - this.lastFrame - QUANTUM_FRAMES) / QUANTUM_FRAMES);
      stats.skippedQuanta += skipped;
      stats.droppedQuanta += skipped;
    }
    this.lastFrame = frame;
    this.enteredAt_s = time_s;
    const at = this.written % this.ringFrames;
    const n = channels.length;
    if (n === 0) {
      this.ring.fill(0, at, at + QUANTUM_FRAMES);
    } else {
      const first = channels[0]!;
      if (n === 1) {
        // A plain loop: subarray() would allocate a view object per quantum.
        const ring = this.ring;
        for (let i = 0; i < QUANTUM_FRAMES; i++) ring[at + i] = first[i] ?? 0;
      } else {
        const scale = 1 / n;
        for (let i = 0; i < QUANTUM_FRAMES; i++) {
          let sum = 0;
          for (let c = 0; c < n; c++) sum += channels[c]![i] ?? 0;
          this.ring[at + i] = sum * scale;
        }
      }
    }
    this.written += QUANTUM_FRAMES;
    // Reader too slow: the oldest unsent quanta have just been overwritten.
    if (this.written - this.sent > this.ringFrames) {
      const lost = this.written - this.sent - this.ringFrames;
      stats.overwrittenQuanta += lost / QUANTUM_FRAMES;
      stats.droppedQuanta += lost / QUANTUM_FRAMES;
      this.sent += lost;
    }
    this.flush();
    if (stats.quanta % this.options.statsEveryQuanta === 0) this.port.postMessage(stats);
  }

  /** A buffer back from the reader. Buffers of another size are not ours and are ignored. */
  giveBack(samples: Float32Array): void {
    if (samples.length === this.blockFrames && this.free < this.pool.length) this.pool[this.free++] = samples;
    this.flush();
  }

  private flush(): void {
    const ring = this.ring;
    const size = this.ringFrames;
    while (this.written - this.sent >= QUANTUM_FRAMES && this.free > 0) {
      const buffer = this.pool[--this.free]!;
      const frames = Math.min(this.written - this.sent, this.blockFrames);
      // Two straight runs (before and after the ring's end) instead of a wrap test per sample.
      const from = this.sent % size;
      const first = Math.min(frames, size - from);
      for (let i = 0; i < first; i++) buffer[i] = ring[from + i]!;
      for (let i = first; i < frames; i++) buffer[i] = ring[i - first]!;
      const b = this.block;
      b.samples = buffer;
      b.frames = frames;
      b.startFrame = this.sent;
      // The block's last quantum entered `written - (sent + frames)` frames before the newest one.
      b.enteredAt_s = this.enteredAt_s - (this.written - this.sent - frames) / this.options.sampleRateHz;
      this.transfer[0] = buffer.buffer as ArrayBuffer;
      this.sent += frames;
      this.stats.blocksSent++;
      this.port.postMessage(b, this.transfer);
    }
    const backlog = (this.written - this.sent) / QUANTUM_FRAMES;
    this.stats.backlogQuanta = backlog;
    if (backlog > this.stats.maxBacklogQuanta) this.stats.maxBacklogQuanta = backlog;
  }
}
