// No request leaves the page's origin, and the Content-Security-Policy allows nothing else:
// sent as a header and as a <meta>, no inline script.

import { spawn } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { analyzeFile, ARCTIC, fixture, openApp, repoRoot } from './support.ts';
import { builtinModelNamed, dropFile, settled } from './drop-helpers.ts';

test('every request stays on the origin while the app loads and analyses', async ({ page, baseURL }) => {
  const origin = new URL(baseURL!).origin;
  const requests: string[] = [];
  page.on('request', (r) => requests.push(r.url()));
  page.context().on('request', (r) => requests.push(r.url())); // also the worker's fetch of the WASM

  await openApp(page);
  await analyzeFile(page, ARCTIC);
  await analyzeFile(page, { name: 'noise.txt', mimeType: 'text/plain', buffer: Buffer.from('x') });

  const local = (u: string) => u.startsWith('data:') || u.startsWith('blob:') || new URL(u).origin === origin;
  expect(requests.length).toBeGreaterThan(2);
  expect(requests.filter((u) => !local(u))).toEqual([]);
  expect(requests.some((u) => u.endsWith('.wasm'))).toBe(true);
});

test('the CSP is sent as a header, repeated in a <meta>, and the page has no inline script', async ({ page }) => {
  const response = await page.goto('/');
  const header = response!.headers()['content-security-policy'] ?? '';
  const meta = await page.locator('meta[http-equiv="Content-Security-Policy"]').getAttribute('content');
  expect(meta).toBeTruthy();
  const directives = (policy: string) =>
    new Map(policy.split(';').map((d) => d.trim().split(/\s+/)).map(([name, ...values]) => [name, values.join(' ')]));
  const h = directives(header);
  for (const [name, values] of directives(meta!)) expect(h.get(name), name).toBe(values);
  expect(h.get('default-src')).toBe("'self'");
  expect(h.get('script-src')).toBe("'self' 'wasm-unsafe-eval'");
  expect(h.get('connect-src')).toBe("'self'");
  expect(header).not.toContain('unsafe-inline');
  expect(header).not.toMatch(/'unsafe-eval'/);

  const inline = await page.evaluate(() => [...document.scripts].filter((s) => !s.src).length);
  expect(inline).toBe(0);

  // The policy is enforced: an inline script injected now does not run.
  const ran = await page.evaluate(() => {
    const s = document.createElement('script');
    s.textContent = 'window.__inlineRan = true';
    document.head.append(s);
    return (window as unknown as { __inlineRan?: boolean }).__inlineRan === true;
  });
  expect(ran).toBe(false);
});

/** Exports `format` and waits for its downloads. */
async function exportAs(page: Page, format: string, downloads = 1) {
  const waits = Array.from({ length: downloads }, () => page.waitForEvent('download', { timeout: 30_000 }));
  await page.getByLabel('Export format').selectOption(format);
  await page.getByRole('button', { name: 'Export' }).click();
  for (const d of await Promise.all(waits)) await d.path();
}

test('no request leaves the origin across the whole flow, and the WASM is fetched once per page', async ({
  page,
  baseURL,
}) => {
  test.setTimeout(90_000);
  const origin = new URL(baseURL!).origin;
  const requests: string[] = [];
  page.context().on('request', (r) => requests.push(r.url())); // the page, its worker, media and downloads
  const local = (u: string) => u.startsWith('data:') || u.startsWith('blob:') || new URL(u).origin === origin;

  await openApp(page);
  expect(requests.filter((u) => u.endsWith('.wasm'))).toHaveLength(1);
  // Drop, play, pause, seek, settings, a model file, every export (the video too).
  await dropFile(page, fixture('voices/en+f2/aa_word-a.wav'));
  await settled(page);
  await page.getByRole('button', { name: 'Play' }).click();
  await page.waitForTimeout(200);
  // The clip lasts half a second: it may have ended already.
  const pause = page.getByRole('button', { name: 'Pause' });
  if (await pause.isEnabled()) await pause.click();
  await page.getByRole('img', { name: 'Timeline' }).click();
  await page.getByLabel('Frames per second').selectOption('24');
  await page.getByLabel('Model file').setInputFiles({
    name: 'voice.json',
    mimeType: 'application/json',
    buffer: Buffer.from(builtinModelNamed('privacy voice')),
  });
  await expect.poll(() => page.evaluate(() => window.__lipsurf!.flow!.modelName())).toBe('privacy voice');
  for (const format of ['json', 'csv', 'rhubarb-tsv', 'rhubarb-json', 'rhubarb-xml', 'dat']) await exportAs(page, format);
  await exportAs(page, 'png', 2);
  await page.getByLabel('Video size').selectOption('128');
  await exportAs(page, 'webm');
  // A take opened from the Live page's hash, and the other pages of the app.
  const id = await page.evaluate(
    (b) => window.__lipsurf!.stores!.saveTake(new Uint8Array(b).buffer, 'take.wav'),
    [...readFileSync(ARCTIC)],
  );
  await page.goto(`/index.html#take=${id}`);
  await settled(page);
  for (const other of ['/train.html', '/live.html']) {
    await page.goto(other);
    await page.waitForLoadState('networkidle');
  }
  await page.goto('/');
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 15_000 });

  expect(requests.length).toBeGreaterThan(5);
  expect(requests.filter((u) => !local(u))).toEqual([]);
});

test('the dev server sends the same Content-Security-Policy as the preview server', async ({ page }) => {
  test.setTimeout(60_000);
  const preview = (await page.goto('/'))!.headers()['content-security-policy'];
  expect(preview).toContain("default-src 'self'");
  const port = 5400 + Math.floor(Math.random() * 400);
  const dev = spawn(process.execPath, ['node_modules/vite/bin/vite.js', '--port', String(port), '--strictPort'], {
    cwd: repoRoot,
    stdio: 'ignore',
  });
  try {
    let header: string | null = null;
    for (let i = 0; i < 100 && header === null; i++) {
      try {
        const r = await fetch(`http://127.0.0.1:${port}/`);
        header = r.headers.get('content-security-policy');
        expect(await r.text()).toContain('http-equiv="Content-Security-Policy"');
      } catch {
        await new Promise((r) => setTimeout(r, 200));
      }
    }
    expect(header).toBe(preview);
  } finally {
    dev.kill();
  }
});
