// Helpers of the flow specs: drop a file with a real drop event, read the readout, and read
// the timeline the page shows.

import { readFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { expect, test, type Page } from '@playwright/test';
import { recordCspViolations, repoRoot } from './support.ts';

/** The built-in model's document under another name (a valid model file a user could pick). */
export function builtinModelNamed(name: string): string {
  const doc = JSON.parse(readFileSync(join(repoRoot, 'core/lib/assets/builtin-model.json'), 'utf8'));
  doc.name = name;
  return JSON.stringify(doc);
}

/**
 * Drops `file` (a path, or a name and bytes) on the page: a DataTransfer holding the File is
 * built in the page and dragenter, dragover and drop are dispatched on the body, as a
 * browser does when a file is dragged in from the desktop.
 */
export async function dropFile(page: Page, file: string | { name: string; type: string; bytes: Buffer }) {
  const { name, type, bytes } =
    typeof file === 'string' ? { name: basename(file), type: 'audio/wav', bytes: readFileSync(file) } : file;
  const dataTransfer = await page.evaluateHandle(
    ({ name, type, base64 }) => {
      const raw = atob(base64);
      const data = new Uint8Array(raw.length);
      for (let i = 0; i < raw.length; i++) data[i] = raw.charCodeAt(i);
      const dt = new DataTransfer();
      dt.items.add(new File([data], name, { type }));
      return dt;
    },
    { name, type, base64: bytes.toString('base64') },
  );
  await page.dispatchEvent('body', 'dragenter', { dataTransfer });
  await page.dispatchEvent('body', 'dragover', { dataTransfer });
  await expect(page.locator('#drop-zone')).toBeVisible();
  await page.dispatchEvent('body', 'drop', { dataTransfer });
  await expect(page.locator('#drop-zone')).toBeHidden();
}

/** Waits for the analysis (started by a pick or a drop) to finish. */
export async function settled(page: Page) {
  await expect(page.locator('#app')).toHaveAttribute('data-state', /^(done|error)$/, { timeout: 20_000 });
}

export interface Readout {
  t_s: number;
  jaw: number;
  flare: number;
  edges: number;
  corners: number;
}

/** Parses the readout's text: "1.234 s · jaw 0.512 · flare …". */
export function parseReadout(text: string): Readout {
  const num = (label: string) => {
    const m = new RegExp(`${label} (-?\\d+\\.\\d+)`).exec(text);
    if (!m) throw new Error(`no ${label} in the readout “${text}”`);
    return Number(m[1]);
  };
  const t = /^(-?\d+\.\d+) s/.exec(text);
  if (!t) throw new Error(`no time in the readout “${text}”`);
  return { t_s: Number(t[1]), jaw: num('jaw'), flare: num('flare'), edges: num('edges'), corners: num('corners') };
}

export interface ShownTimeline {
  fps: number;
  duration_s: number;
  jaw: number[];
  flare: number[];
  edges: number[];
  corners: number[];
}

/** The timeline the page is showing, as plain arrays. */
export async function shownTimeline(page: Page): Promise<ShownTimeline> {
  const t = await page.evaluate(() => {
    const tl = window.__lipsurf?.flow?.timeline();
    if (!tl) return null;
    return {
      fps: tl.fps,
      duration_s: tl.duration_s,
      jaw: [...tl.jaw],
      flare: [...tl.flare],
      edges: [...tl.edges],
      corners: [...tl.corners],
    };
  });
  if (!t) throw new Error('the page shows no timeline');
  return t;
}

/** Frame k of a timeline as a readout would show it (values rounded to 3 decimals). */
export function frameValues(t: ShownTimeline, k: number) {
  const r = (v: number | undefined) => Number((v ?? NaN).toFixed(3));
  return { jaw: r(t.jaw[k]), flare: r(t.flare[k]), edges: r(t.edges[k]), corners: r(t.corners[k]) };
}

/**
 * For every test of the calling spec: no request leaves the page's origin (workers, media and
 * downloads included), the CSP reports no violation and the page throws no error.
 */
export function guardThePage(): void {
  let requests: string[] = [];
  let errors: string[] = [];
  let violations: () => Promise<string[]> = async () => [];
  test.beforeEach(async ({ page }) => {
    requests = [];
    errors = [];
    page.context().on('request', (r) => requests.push(r.url()));
    page.on('pageerror', (e) => errors.push(e.message));
    violations = await recordCspViolations(page);
  });
  test.afterEach(async ({ baseURL }) => {
    const origin = new URL(baseURL!).origin;
    const local = (u: string) => u.startsWith('data:') || u.startsWith('blob:') || new URL(u).origin === origin;
    expect(requests.filter((u) => !local(u))).toEqual([]);
    expect(errors).toEqual([]);
    expect(await violations()).toEqual([]);
  });
}
