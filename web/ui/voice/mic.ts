// The microphone: getUserMedia with the browser's voice processing off (echo cancellation,
// noise suppression and automatic gain all change the spectrum the analysis measures), an
// AudioContext and the capture worklet, whose blocks go straight to the voice worker.
//
// Opened only from a user's click; `stop()` stops every track and closes the context, and
// the pages call it when the user stops and when the page is left (pagehide).

import workletUrl from '../../worklet/capture.worklet.ts?worker&url';

/** Why the microphone is not available, for the message and the Retry button. */
export type MicProblem = 'denied' | 'none' | 'unplugged' | 'busy' | 'unsupported' | 'failed';

export class MicError extends Error {
  constructor(
    readonly problem: MicProblem,
    message: string,
  ) {
    super(message);
  }
}

export const MIC_MESSAGES: Record<MicProblem, string> = {
  denied:
    'Microphone access was denied. Allow the microphone for this page (the icon at the left of the address bar, or the site settings), then press Retry.',
  none: 'No microphone was found. Connect one, then press Retry.',
  unplugged: 'The microphone was disconnected. Connect it again, then press Retry.',
  busy: 'The microphone is in use by another program or could not be started. Close that program, then press Retry.',
  unsupported: 'This browser cannot record from a microphone here (it needs a secure page and Web Audio worklets).',
  failed: 'The microphone could not be opened.',
};

function micErrorOf(e: unknown): MicError {
  const name = e instanceof DOMException ? e.name : '';
  if (name === 'NotAllowedError' || name === 'SecurityError') return new MicError('denied', MIC_MESSAGES.denied);
  if (name === 'NotFoundError' || name === 'OverconstrainedError') return new MicError('none', MIC_MESSAGES.none);
  if (name === 'NotReadableError' || name === 'AbortError') return new MicError('busy', MIC_MESSAGES.busy);
  if (e instanceof MicError) return e;
  return new MicError('failed', `${MIC_MESSAGES.failed} (${e instanceof Error ? e.message : String(e)})`);
}

/**
 * Chromium's audio clock jumps by a few device buffers (7–28 quanta seen) during the first
 * tens of milliseconds of a new context; a capture node running then counts those as lost.
 * The capture node is made and connected once the clock has run this long (never waiting more than
 * CLOCK_WAIT_MAX_MS, so a context that does not start does not hang the page).
 */
const CLOCK_SETTLE_S = 0.2;
const CLOCK_WAIT_MAX_MS = 2000;

async function clockSettled(context: AudioContext): Promise<void> {
  const until = performance.now() + CLOCK_WAIT_MAX_MS;
  while (context.currentTime < CLOCK_SETTLE_S && performance.now() < until) {
    await new Promise((resolve) => setTimeout(resolve, 20));
  }
}

export class Microphone {
  private stopped = false;

  private constructor(
    readonly context: AudioContext,
    readonly stream: MediaStream,
    readonly node: AudioWorkletNode,
    private readonly source: MediaStreamAudioSourceNode,
  ) {}

  /** Asks for the microphone and starts capturing; `onLost` is called if the device goes away. */
  static async open(onLost: (e: MicError) => void): Promise<Microphone> {
    if (!navigator.mediaDevices?.getUserMedia || typeof AudioWorkletNode === 'undefined') {
      throw new MicError('unsupported', MIC_MESSAGES.unsupported);
    }
    let stream: MediaStream;
    try {
      stream = await navigator.mediaDevices.getUserMedia({
        audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false, channelCount: 1 },
        video: false,
      });
    } catch (e) {
      throw micErrorOf(e);
    }
    const context = new AudioContext({ latencyHint: 'interactive' });
    try {
      await context.audioWorklet.addModule(workletUrl);
      if (context.state !== 'running') await context.resume();
      await clockSettled(context);
      const source = context.createMediaStreamSource(stream);
      const node = new AudioWorkletNode(context, 'lipsurf-capture', { numberOfInputs: 1, numberOfOutputs: 0 });
      source.connect(node);
      const mic = new Microphone(context, stream, node, source);
      for (const track of stream.getAudioTracks()) {
        track.addEventListener('ended', () => {
          if (!mic.stopped) {
            mic.stop();
            onLost(new MicError('unplugged', MIC_MESSAGES.unplugged));
          }
        });
      }
      return mic;
    } catch (e) {
      for (const t of stream.getTracks()) t.stop();
      await context.close().catch(() => undefined);
      throw micErrorOf(e);
    }
  }

  /** The worklet's blocks go to `port` (the voice worker's end of a channel). */
  connect(port: MessagePort): void {
    this.node.port.postMessage({ type: 'connect', port }, [port]);
  }

  get sampleRateHz(): number {
    return this.context.sampleRate;
  }

  get isStopped(): boolean {
    return this.stopped;
  }

  /** Stops every track and closes the audio context. */
  stop(): void {
    if (this.stopped) return;
    this.stopped = true;
    for (const t of this.stream.getTracks()) t.stop();
    this.source.disconnect();
    this.node.port.close();
    void this.context.close().catch(() => undefined);
  }
}
