// Bad inputs give a clear message in the page and the previous file's results stay usable;
// settings re-render the timeline at once; Cancel stops a long analysis.

import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { join } from 'node:path';
import { ARCTIC, openApp, repoRoot, wavHeader } from './support.ts';
import { dropFile, settled, shownTimeline, guardThePage } from './drop-helpers.ts';

guardThePage();

/** A mono 16-bit PCM WAV file of `samples`. */
function wav(rateHz: number, samples: Int16Array, formatCode = 1): Buffer {
  const data = Buffer.from(samples.buffer, samples.byteOffset, samples.byteLength);
  return Buffer.concat([wavHeader(rateHz, data.length, 1, formatCode), data]);
}

/** What must survive an error: the readout's timeline, the pulse count, a working Play button. */
async function previousResults(page: Page) {
  const t = await shownTimeline(page);
  return { frames: t.jaw.length, fps: t.fps, pulses: await page.getByTestId('pulse-count').textContent() };
}

test('not audio, empty, no voiced speech and undecodable files: a message each, the previous results kept', async ({
  page,
}) => {
  await openApp(page);
  await dropFile(page, ARCTIC);
  await settled(page);
  const before = await previousResults(page);

  const cases: { name: string; type: string; bytes: Buffer; message: RegExp }[] = [
    { name: 'notes.txt', type: 'text/plain', bytes: Buffer.from('not a sound at all'), message: /could not be decoded as audio/ },
    { name: 'empty.wav', type: 'audio/wav', bytes: Buffer.alloc(0), message: /is empty/ },
    {
      name: 'silence.wav',
      type: 'audio/wav',
      bytes: wav(16_000, new Int16Array(16_000)),
      message: /no voiced speech/,
    },
    {
      name: 'broken.wav',
      type: 'audio/wav',
      bytes: wav(16_000, Int16Array.from({ length: 4000 }, (_, i) => (i * 7919) % 30000), 0x55),
      message: /broken\.wav could not be analysed: .+/,
    },
  ];
  for (const c of cases) {
    await dropFile(page, c);
    await settled(page);
    await expect(page.getByRole('alert')).toHaveText(c.message);
    expect(await previousResults(page)).toEqual(before);
    await expect(page.getByRole('button', { name: 'Play' })).toBeEnabled();
  }
  // The previous file still plays and exports.
  await page.getByRole('button', { name: 'Play' }).click();
  await expect(page.getByRole('button', { name: 'Pause' })).toBeEnabled();
  await page.getByRole('button', { name: 'Pause' }).click();
  const download = page.waitForEvent('download');
  await page.getByLabel('Export format').selectOption('csv');
  await page.getByRole('button', { name: 'Export' }).click();
  expect((await download).suggestedFilename()).toBe('arctic_a0007.csv');
});

test('settings re-render the timeline at once; a bad model file is refused and the model kept', async ({ page }) => {
  await openApp(page);
  await dropFile(page, ARCTIC);
  await settled(page);
  const at30 = await shownTimeline(page);
  expect(at30.fps).toBe(30);

  await page.getByLabel('Frames per second').selectOption('24');
  await expect.poll(async () => (await shownTimeline(page)).fps).toBe(24);
  const at24 = await shownTimeline(page);
  expect(at24.jaw.length).toBeLessThan(at30.jaw.length);

  // Without smoothing the curves are rougher: more total variation.
  const variation = (v: number[]) => v.reduce((s, x, i) => s + (i ? Math.abs(x - v[i - 1]!) : 0), 0);
  await page.getByLabel('Smoothing (ms)').fill('0');
  await page.getByLabel('Smoothing (ms)').press('Enter');
  await expect.poll(async () => variation((await shownTimeline(page)).jaw)).toBeGreaterThan(variation(at24.jaw));

  const closuresOn = await shownTimeline(page);
  await page.getByLabel('Automatic closures (b, m, p)').uncheck();
  await expect.poll(async () => (await shownTimeline(page)).jaw.join()).not.toBe(closuresOn.jaw.join());

  // An out-of-range value is refused by the core with its reason; the timeline stays.
  const kept = await shownTimeline(page);
  await page.getByLabel('Bridge silences shorter than (s)').fill('50');
  await page.getByLabel('Bridge silences shorter than (s)').press('Enter');
  await expect(page.getByRole('alert')).toContainText('short_silence_s');
  expect((await shownTimeline(page)).jaw).toEqual(kept.jaw);
  await page.getByLabel('Bridge silences shorter than (s)').fill('0.5');
  await page.getByLabel('Bridge silences shorter than (s)').press('Enter');

  await page.getByLabel('Model file').setInputFiles({
    name: 'not-a-model.json',
    mimeType: 'application/json',
    buffer: Buffer.from('{"format":"something-else"}'),
  });
  await expect(page.getByRole('alert')).toContainText('not-a-model.json');
  await expect(page.getByRole('alert')).toContainText('not a lipsurf model');
  await expect(page.getByLabel('Model', { exact: true })).toHaveValue('builtin');
  const builtinName = await page.evaluate(() => window.__lipsurf!.flow!.modelName());
  expect(builtinName).not.toBeNull();

  // A valid model document (the built-in one, renamed) is used at once.
  const doc = JSON.parse(readFileSync(join(repoRoot, 'core/lib/assets/builtin-model.json'), 'utf8'));
  doc.name = 'renamed voice';
  await page.getByLabel('Model file').setInputFiles({
    name: 'voice.json',
    mimeType: 'application/json',
    buffer: Buffer.from(JSON.stringify(doc)),
  });
  await expect.poll(() => page.evaluate(() => window.__lipsurf!.flow!.modelName())).toBe('renamed voice');
  await expect(page.getByLabel('Model', { exact: true })).toHaveValue('file:voice.json');
});

test('Cancel stops a long analysis; the previous file stays and still exports', async ({ page }) => {
  await openApp(page);
  await dropFile(page, ARCTIC);
  await settled(page);
  const before = await previousResults(page);

  // 10 minutes of speech: the arctic sentence 150 times.
  const arctic = readFileSync(ARCTIC);
  const pcm = arctic.subarray(44);
  const long = Buffer.concat([arctic.subarray(0, 44), ...Array.from({ length: 150 }, () => pcm)]);
  long.writeUInt32LE(36 + pcm.length * 150, 4);
  long.writeUInt32LE(pcm.length * 150, 40);
  await dropFile(page, { name: 'long.wav', type: 'audio/wav', bytes: long });
  const cancel = page.getByRole('button', { name: 'Cancel' });
  await expect(cancel).toBeVisible();
  await cancel.click();
  await settled(page);
  await expect(page.getByRole('alert')).toHaveText(/cancelled/);
  await expect(cancel).toBeHidden();
  expect(await previousResults(page)).toEqual(before);
  const download = page.waitForEvent('download');
  await page.getByLabel('Export format').selectOption('rhubarb-tsv');
  await page.getByRole('button', { name: 'Export' }).click();
  expect((await download).suggestedFilename()).toBe('arctic_a0007.tsv');
});
