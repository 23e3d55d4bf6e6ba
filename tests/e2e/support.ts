// Shared by the specs: paths, the native CLI, and helpers that read the page's test hook.

import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { expect, type Page } from '@playwright/test';

export const repoRoot = fileURLToPath(new URL('../..', import.meta.url));
export const fixture = (relative: string) => join(repoRoot, 'tests', 'fixtures', relative);
export const ARCTIC = fixture('real/arctic_a0007.wav');

/**
 * A canonical 44-byte WAV header of 16-bit samples (`formatCode` 1 = PCM) whose data chunk
 * claims `dataBytes`: for the files the tests build.
 */
export function wavHeader(rateHz: number, dataBytes: number, channels = 1, formatCode = 1): Buffer {
  const h = Buffer.alloc(44);
  h.write('RIFF', 0, 'latin1');
  h.writeUInt32LE(36 + dataBytes, 4);
  h.write('WAVEfmt ', 8, 'latin1');
  h.writeUInt32LE(16, 16);
  h.writeUInt16LE(formatCode, 20);
  h.writeUInt16LE(channels, 22);
  h.writeUInt32LE(rateHz, 24);
  h.writeUInt32LE(rateHz * 2 * channels, 28);
  h.writeUInt16LE(2 * channels, 32);
  h.writeUInt16LE(16, 34);
  h.write('data', 36, 'latin1');
  h.writeUInt32LE(dataBytes, 40);
  return h;
}

/** The CLI's `analyze` document (issue 2's contract). */
export interface TimelineDocument {
  format: string;
  version: number;
  sample_rate_hz: number;
  duration_s: number;
  segments: { start_s: number; end_s: number; kind: string }[];
  pulses: { t_s: number; period_s: number; f0_hz: number; mean_khz: number; variance_khz2: number }[];
}

export function cliBinary(): string {
  const target = process.env['CARGO_TARGET_DIR'] ?? join(repoRoot, 'target');
  return join(target, 'release', process.platform === 'win32' ? 'lipsurf.exe' : 'lipsurf');
}

/** Runs `lipsurf analyze FILE` (the release build that `npm test` makes before Playwright). */
export function cliAnalyze(file: string): TimelineDocument {
  const bin = cliBinary();
  if (!existsSync(bin)) throw new Error(`${bin} is missing: run cargo build --release -p lipsurf-cli`);
  const out = execFileSync(bin, ['analyze', file], { encoding: 'utf8', maxBuffer: 256 * 1024 * 1024 });
  return JSON.parse(out) as TimelineDocument;
}

/** The page's last analysis as plain arrays (typed arrays do not cross page.evaluate as such). */
export async function lastAnalysis(page: Page) {
  return page.evaluate(() => {
    const last = window.__lipsurf?.last;
    if (!last) return null;
    const a = last.analysis;
    return {
      fileName: last.fileName,
      source: last.source,
      sample_rate_hz: a.sample_rate_hz,
      duration_s: a.duration_s,
      pulses: {
        t_s: [...a.pulses.t_s],
        period_s: [...a.pulses.period_s],
        f0_hz: [...a.pulses.f0_hz],
        mean_khz: [...a.pulses.mean_khz],
        variance_khz2: [...a.pulses.variance_khz2],
      },
      segments: { start_s: [...a.segments.start_s], end_s: [...a.segments.end_s], kind: [...a.segments.kind] },
    };
  });
}

/** Opens the app and waits until the worker has loaded the WASM module. */
export async function openApp(page: Page): Promise<void> {
  await page.goto('/');
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 15_000 });
}

/** Picks `file` in the "Audio file" input and waits for the analysis to finish. */
export async function analyzeFile(page: Page, file: string | { name: string; mimeType: string; buffer: Buffer }) {
  await page.getByLabel('Audio file').setInputFiles(file);
  await expect(page.locator('#app')).toHaveAttribute('data-state', /^(done|error)$/, { timeout: 20_000 });
}

/** Collects CSP violations reported in the page (the listener is installed before any script runs). */
export async function recordCspViolations(page: Page): Promise<() => Promise<string[]>> {
  await page.addInitScript(() => {
    const seen: string[] = [];
    (window as unknown as { __cspViolations: string[] }).__cspViolations = seen;
    document.addEventListener('securitypolicyviolation', (e) => seen.push(`${e.violatedDirective}: ${e.blockedURI}`));
  });
  return () => page.evaluate(() => (window as unknown as { __cspViolations: string[] }).__cspViolations);
}
