// The page loads the WASM module in its worker, analyses a picked file and shows the result;
// bad files and bad samples give messages, never a dead page.

import { expect, test } from '@playwright/test';
import { readFileSync } from 'node:fs';
import { analyzeFile, ARCTIC, lastAnalysis, openApp, recordCspViolations, wavHeader } from './support.ts';

test('loads the WASM analysis and shows the pulses of a real recording', async ({ page }) => {
  const violations = await recordCspViolations(page);
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await openApp(page);
  await analyzeFile(page, ARCTIC);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await expect(page.getByRole('alert')).toBeHidden();

  const pulses = Number(await page.getByTestId('pulse-count').textContent());
  expect(pulses).toBeGreaterThan(100); // 4 s of speech, about half of it voiced at 100–200 Hz
  await expect(page.locator('#result-duration')).toHaveText(/^4\.000 s at 16000 Hz$/);
  await expect(page.locator('#result-segments')).toHaveText(/^\d+ silence, [1-9]\d* voiced, \d+ unvoiced$/);
  await expect(page.locator('#result-source')).toContainText('lipsurf WAV reader');

  const last = await lastAnalysis(page);
  expect(last?.pulses.t_s.length).toBe(pulses);

  // The plot shows the track: some pixels have the track colour (reddish), which nothing else uses.
  const plane = page.getByRole('img', { name: 'Moment plane' });
  await expect(plane).toBeVisible();
  const trackPixels = await plane.evaluate((canvas: HTMLCanvasElement) => {
    const ctx = canvas.getContext('2d')!;
    const { data } = ctx.getImageData(0, 0, canvas.width, canvas.height);
    let n = 0;
    for (let i = 0; i < data.length; i += 4) if (data[i]! > 150 && data[i + 1]! < 120 && data[i + 2]! < 110) n++;
    return n;
  });
  expect(trackPixels).toBeGreaterThan(pulses);

  expect(errors).toEqual([]);
  expect(await violations()).toEqual([]);
});

test('a file that is not audio, and an empty file, give a message and keep the previous results', async ({
  page,
}) => {
  await openApp(page);
  await analyzeFile(page, ARCTIC);
  const before = await page.getByTestId('pulse-count').textContent();

  await analyzeFile(page, { name: 'notes.txt', mimeType: 'text/plain', buffer: Buffer.from('not a sound at all') });
  await expect(page.getByRole('alert')).toContainText('could not be decoded as audio');
  await expect(page.getByTestId('pulse-count')).toHaveText(before ?? '');

  await analyzeFile(page, { name: 'empty.wav', mimeType: 'audio/wav', buffer: Buffer.alloc(0) });
  await expect(page.getByRole('alert')).toHaveText('“empty.wav” is empty.');

  // A 44-byte WAV that is all header and no samples.
  const headerOnly = wavHeader(16_000, 0);
  await analyzeFile(page, { name: 'header-only.wav', mimeType: 'audio/wav', buffer: headerOnly });
  await expect(page.getByRole('alert')).toBeVisible();
  await expect(page.getByTestId('pulse-count')).toHaveText(before ?? '');

  // And the page still works afterwards.
  await analyzeFile(page, ARCTIC);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await expect(page.getByRole('alert')).toBeHidden();
});

test('a truncated WAV is analysed as far as it goes, and the page says which reader read it', async ({
  page,
}) => {
  await openApp(page);
  const whole = readFileSync(ARCTIC);
  expect(whole.subarray(36, 40).toString('latin1')).toBe('data'); // canonical 44-byte header
  const half = whole.subarray(0, 44 + 32_000 * 2); // 2 s of the 4 s the header announces
  await analyzeFile(page, { name: 'half.wav', mimeType: 'audio/wav', buffer: half });
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await expect(page.locator('#result-source')).toContainText('browser decoder at 16000 Hz');
  await expect(page.locator('#result-source')).toContainText('the lipsurf WAV reader refused it: not a readable WAV');
  await expect(page.locator('#result-duration')).toHaveText(/^2\.000 s at 16000 Hz$/);
  expect(Number(await page.getByTestId('pulse-count').textContent())).toBeGreaterThan(50);
});

test('bad samples come back from the facade as errors, and the module stays usable', async ({ page }) => {
  await openApp(page);
  const outcomes = await page.evaluate(async () => {
    const hook = window.__lipsurf!;
    const attempt = async (samples: Float32Array, sampleRateHz: number) => {
      try {
        await hook.analyzePcm({ samples, sampleRateHz });
        return 'ok';
      } catch (e) {
        return e instanceof Error ? e.message : String(e);
      }
    };
    const nan = new Float32Array(1000);
    nan[500] = Number.NaN;
    return {
      nan: await attempt(nan, 16000),
      inf: await attempt(new Float32Array([0, Number.POSITIVE_INFINITY]), 16000),
      empty: await attempt(new Float32Array(0), 16000),
      zeroRate: await attempt(new Float32Array(100), 0),
      notWav: await hook.analyzeWav(new TextEncoder().encode('RIFF but not really').buffer).then(
        () => 'ok',
        (e: unknown) => (e instanceof Error ? e.message : String(e)),
      ),
    };
  });
  expect(outcomes.nan).toContain('sample 500 (at 0.031 s) is not a finite number');
  expect(outcomes.inf).toContain('sample 1 (at 0.000 s) is not a finite number');
  expect(outcomes.empty).toContain('no samples');
  expect(outcomes.zeroRate).toContain('0 Hz');
  expect(outcomes.notWav).toContain('not a readable WAV file');
  for (const message of Object.values(outcomes)) expect(message).not.toContain('crashed');

  // The same worker (no restart) still analyses a real file.
  await analyzeFile(page, ARCTIC);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
});
