// Microphone capture on the audio rendering thread: every render quantum is mixed to mono into
// a preallocated ring and forwarded, raw, in blocks from a fixed pool of buffers that the
// reader sends back (see shared/capture-ring.ts): one quantum per block while the voice worker
// keeps up, the whole backlog in a few blocks after it stalled. Nothing is allocated in process().
//
// The page hands the worklet a MessagePort of the voice worker ({type: 'connect', port}), so
// samples go straight to the analysis without passing through the page's busy main thread;
// until then (or without one) blocks go to the node's own port.

import { CaptureRing, QUANTUM_FRAMES, type CapturePort, type CaptureReturn } from '../shared/capture-ring.ts';

/**
 * Seconds of audio the ring holds: the voice worker may stall this long (a busy machine, a
 * garbage collection, a model being built) before a quantum is lost. Memory is cheap: 10 s at
 * 48 kHz is 1.9 MB, allocated once.
 */
const RING_SECONDS = 10;
/** 32 buffers of up to 32 quanta (85 ms at 48 kHz) each: 2.7 s more can be in flight. */
const POOL_BLOCKS = 32;
const BLOCK_QUANTA = 32;
/** A stats message about twice a second at 48 kHz. */
const STATS_EVERY_QUANTA = 188;

declare const currentFrame: number;

/** What process() passes for an input with no channels (one shared array, not a new one per call). */
const NO_CHANNELS: Float32Array[] = [];

class CaptureProcessor extends AudioWorkletProcessor {
  private target: CapturePort;
  private readonly ring: CaptureRing;

  constructor() {
    super();
    this.target = this.port;
    const forward: CapturePort = { postMessage: (m, t) => this.target.postMessage(m, t) };
    this.ring = new CaptureRing(forward, {
      ringQuanta: Math.ceil((RING_SECONDS * sampleRate) / QUANTUM_FRAMES),
      poolBlocks: POOL_BLOCKS,
      blockQuanta: BLOCK_QUANTA,
      sampleRateHz: sampleRate,
      statsEveryQuanta: STATS_EVERY_QUANTA,
    });
    const onReturn = (event: { data: unknown }) => {
      const m = event.data as CaptureReturn | { type: 'connect'; port: MessagePort };
      if (m.type === 'return') for (const buffer of m.buffers) this.ring.giveBack(buffer);
      else if (m.type === 'connect') {
        this.target = m.port;
        m.port.onmessage = onReturn;
      }
    };
    this.port.onmessage = onReturn;
  }

  process(inputs: Float32Array[][]): boolean {
    this.ring.process(inputs[0] ?? NO_CHANNELS, currentFrame, currentTime);
    return true;
  }
}

registerProcessor('lipsurf-capture', CaptureProcessor);
