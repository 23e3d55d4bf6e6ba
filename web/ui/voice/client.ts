// The page's side of the voice worker: typed requests answered by id, plus the stream's
// 'live' and 'capture-stats' messages for whoever listens.

import {
  voiceTransferables,
  type FromVoiceWorker,
  type ToVoiceWorker,
} from '../../shared/voice-protocol.ts';

type Answer = Exclude<FromVoiceWorker, { type: 'ready' | 'live' | 'capture-stats' }>;
type LiveMessage = Extract<FromVoiceWorker, { type: 'live' }>;
type StatsMessage = Extract<FromVoiceWorker, { type: 'capture-stats' }>;
/** A request without its id (the client numbers them). */
export type VoiceRequest = ToVoiceWorker extends infer T ? (T extends { id: number } ? Omit<T, 'id'> : never) : never;

export class VoiceClient {
  private readonly worker: Worker;
  private readonly pending = new Map<number, { resolve: (a: Answer) => void; reject: (e: Error) => void }>();
  private nextId = 1;
  readonly ready: Promise<void>;
  onLive: ((m: LiveMessage) => void) | null = null;
  onStats: ((m: StatsMessage) => void) | null = null;

  constructor() {
    this.worker = new Worker(new URL('../../worker/voice.worker.ts', import.meta.url), { type: 'module', name: 'voice' });
    this.ready = new Promise((resolve, reject) => {
      this.worker.onmessage = (event: MessageEvent<FromVoiceWorker>) => {
        const m = event.data;
        if (m.type === 'ready') resolve();
        else if (m.type === 'live') this.onLive?.(m);
        else if (m.type === 'capture-stats') this.onStats?.(m);
        else if (m.type === 'error' && m.id === null) reject(new Error(m.message));
        else this.settle(m);
      };
      this.worker.onerror = (e) => {
        const error = new Error(`the voice worker failed: ${e.message || 'it could not start'}`);
        reject(error);
        for (const p of this.pending.values()) p.reject(error);
        this.pending.clear();
      };
    });
    this.ready.catch(() => undefined);
  }

  private settle(m: Answer): void {
    const p = this.pending.get(m.id ?? -1);
    if (!p) return;
    this.pending.delete(m.id ?? -1);
    if (m.type === 'error') p.reject(new Error(m.message));
    else p.resolve(m);
  }

  /** Sends a request and resolves with its answer of type `expect`. */
  async request<K extends Answer['type']>(request: VoiceRequest, expect: K): Promise<Extract<Answer, { type: K }>> {
    await this.ready;
    const id = this.nextId++;
    const message = { ...request, id } as ToVoiceWorker;
    const answer = await new Promise<Answer>((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage(message, voiceTransferables(message) as Transferable[]);
    });
    if (answer.type !== expect) throw new Error(`the voice worker answered ${answer.type}, not ${expect}`);
    return answer as Extract<Answer, { type: K }>;
  }
}
