// Microphone capture on the audio rendering thread: every render quantum is mixed to mono into
// a preallocated ring and forwarded, raw, in one-quantum blocks from a fixed pool of buffers
// that the reader sends back (see shared/capture-ring.ts). Nothing is allocated in process().
//
// The page hands the worklet a MessagePort of the voice worker ({type: 'connect', port}), so
// samples go straight to the analysis without passing through the page's busy main thread;
// until then (or without one) blocks go to the node's own port.

import { CaptureRing, type CapturePort, type CaptureReturn } from '../shared/capture-ring.ts';

/** About 1.4 s of ring at 48 kHz; 64 one-quantum blocks in flight (170 ms). */
const RING_QUANTA = 512;
const POOL_BLOCKS = 64;
const BLOCK_QUANTA = 1;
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
      ringQuanta: RING_QUANTA,
      poolBlocks: POOL_BLOCKS,
      blockQuanta: BLOCK_QUANTA,
      sampleRateHz: sampleRate,
      statsEveryQuanta: STATS_EVERY_QUANTA,
    });
    const onReturn = (event: { data: unknown }) => {
      const m = event.data as CaptureReturn | { type: 'connect'; port: MessagePort };
      if (m.type === 'return') this.ring.giveBack(m.samples);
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
