// Playback through WebAudio, and the media time of the sound reaching the speakers now.
//
// The time comes from the AudioContext clock only: `getOutputTimestamp()` says which
// context time was being output at which `performance.now()`, so the context time at the
// speakers now is `contextTime + (performance.now() - performanceTime)`. Where the browser
// gives no timestamp yet, `currentTime - outputLatency - baseLatency` stands in. Never
// Date.now(), never summed rAF deltas: those drift away from the audio.

/** Where the media is at a given context time: `offset_s + (ctxTime - ctxStart_s) * rate`. */
export interface PlaybackAnchor {
  ctxStart_s: number;
  offset_s: number;
  rate: number;
}

/** Media time at context time `ctx_s` for `anchor`, clamped to [offset, duration]. */
export function mediaTimeAt(anchor: PlaybackAnchor, ctx_s: number, duration_s: number): number {
  const t = anchor.offset_s + Math.max(0, ctx_s - anchor.ctxStart_s) * anchor.rate;
  return Math.min(duration_s, Math.max(0, t));
}

/** Context time of the audio at the speakers now. */
export function outputContextTime(ctx: AudioContext): number {
  const ts = ctx.getOutputTimestamp();
  const contextTime = ts.contextTime ?? 0;
  const performanceTime = ts.performanceTime ?? 0;
  if (contextTime > 0 && performanceTime > 0) {
    return contextTime + Math.max(0, performance.now() - performanceTime) / 1000;
  }
  return Math.max(0, ctx.currentTime - (ctx.outputLatency || 0) - (ctx.baseLatency || 0));
}

/** Seconds between scheduling and the first sample, so playback starts exactly on the anchor. */
const START_LEAD_S = 0.02;

export class Player {
  private ctx: AudioContext | null = null;
  private buffer: AudioBuffer | null = null;
  private source: AudioBufferSourceNode | null = null;
  private anchor: PlaybackAnchor | null = null;
  private position_s = 0;
  private rate = 1;
  /** Called when playback starts, stops or reaches the end. */
  onStateChange: (playing: boolean) => void = () => undefined;

  get playing(): boolean {
    return this.source !== null;
  }

  get duration_s(): number {
    return this.buffer?.duration ?? 0;
  }

  get playbackRate(): number {
    return this.rate;
  }

  /** The context, created on first use (a user gesture lets it start). */
  context(): AudioContext {
    this.ctx ??= new AudioContext({ latencyHint: 'interactive' });
    return this.ctx;
  }

  /** The anchor of the running playback (for tests and the sync check), or null. */
  currentAnchor(): PlaybackAnchor | null {
    return this.anchor ? { ...this.anchor } : null;
  }

  /** Replaces the audio (stops playback, back to the start). */
  setBuffer(buffer: AudioBuffer | null): void {
    this.stop();
    this.buffer = buffer;
    this.position_s = 0;
  }

  /** Media time of the sound reaching the speakers now, or `ahead_s` seconds from now. */
  time_s(ahead_s = 0): number {
    if (!this.anchor || !this.ctx) return this.position_s;
    return mediaTimeAt(this.anchor, outputContextTime(this.ctx) + ahead_s, this.duration_s);
  }

  async play(): Promise<void> {
    if (!this.buffer || this.source) return;
    const ctx = this.context();
    if (ctx.state !== 'running') await ctx.resume();
    if (this.position_s >= this.duration_s - 1e-3) this.position_s = 0;
    const source = ctx.createBufferSource();
    source.buffer = this.buffer;
    source.playbackRate.value = this.rate;
    source.connect(ctx.destination);
    const when = ctx.currentTime + START_LEAD_S;
    source.start(when, this.position_s);
    this.anchor = { ctxStart_s: when, offset_s: this.position_s, rate: this.rate };
    source.onended = () => {
      if (this.source !== source) return;
      this.source = null;
      this.anchor = null;
      this.position_s = this.duration_s;
      this.onStateChange(false);
    };
    this.source = source;
    this.onStateChange(true);
  }

  pause(): void {
    if (!this.source) return;
    this.position_s = this.time_s();
    this.stop();
    this.onStateChange(false);
  }

  /** Moves to `t_s`; playback continues from there if it was running. */
  seek(t_s: number): void {
    const to = Math.min(this.duration_s, Math.max(0, t_s));
    const wasPlaying = this.playing;
    this.stop();
    this.position_s = to;
    if (wasPlaying) void this.play();
    else this.onStateChange(false);
  }

  /** Playback speed (0.25–4); takes effect at once, re-anchoring the clock. */
  setRate(rate: number): void {
    if (!(rate >= 0.25 && rate <= 4)) return;
    if (this.source && this.ctx && this.anchor) {
      const now = this.ctx.currentTime;
      const at = mediaTimeAt(this.anchor, now, this.duration_s);
      this.source.playbackRate.setValueAtTime(rate, now);
      this.anchor = { ctxStart_s: now, offset_s: at, rate };
    }
    this.rate = rate;
  }

  private stop(): void {
    const s = this.source;
    this.source = null;
    this.anchor = null;
    if (s) {
      s.onended = null;
      try {
        s.stop();
      } catch {
        // Already stopped.
      }
      s.disconnect();
    }
  }
}
