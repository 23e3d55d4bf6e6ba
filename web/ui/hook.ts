// The page's test and bench hook, `window.__lipsurf`: the same engine the page uses, reachable
// from Playwright and from the browser console. Types only; main.ts installs it.

import type { FlowDebug, LoadOutcome } from './flow.ts';
import type { Analysed, PcmAudio } from './lipsurf.ts';

export interface LipsurfHook {
  /** The last load shown on the page. */
  last: (LoadOutcome & { fileName: string }) | null;
  /** Analyse WAV bytes with the core's reader and default settings (the CLI's path). The buffer is transferred. */
  analyzeWav(bytes: ArrayBuffer): Promise<Analysed>;
  /** Analyse mono samples with the default settings. The samples' buffer is transferred. */
  analyzePcm(pcm: PcmAudio): Promise<Analysed>;
  /** The playback flow: the timeline shown, the audio clock and the playback anchor. */
  flow?: FlowDebug;
  /** The shared stores, as the Train and Live pages write them (tests put models and takes there). */
  stores?: {
    saveModel(name: string, json: string): Promise<{ id: string }>;
    saveTake(wav: ArrayBuffer, name: string): Promise<string>;
  };
}

declare global {
  interface Window {
    __lipsurf?: LipsurfHook;
  }
}
