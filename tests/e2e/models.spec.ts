// Saved models: import validates first (a corrupt file and a newer version change nothing),
// names are shown as text, a page killed mid-save leaves no half-written model and the earlier
// ones intact, two tabs saving at once both survive, and a damaged stored record is
// quarantined and reported while the others still load.

import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { repoRoot } from './support.ts';
import { join } from 'node:path';

const BUILTIN = readFileSync(join(repoRoot, 'core/lib/assets/builtin-model.json'), 'utf8');

function withName(name: string): string {
  return JSON.stringify({ ...JSON.parse(BUILTIN), name });
}

async function openTrain(page: Page): Promise<void> {
  await page.goto('/train.html');
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 20_000 });
}

const savedList = (page: Page) => page.getByRole('list', { name: 'Saved models' }).locator('li');

async function importText(page: Page, name: string, text: string): Promise<void> {
  await page.getByLabel('Import a model file').setInputFiles({ name, mimeType: 'application/json', buffer: Buffer.from(text) });
}

test('import: corrupt and newer-version files change nothing; a valid one is listed, its name as text', async ({ page }) => {
  await openTrain(page);
  await expect(savedList(page)).toHaveCount(0);
  await importText(page, 'cut.json', BUILTIN.slice(0, BUILTIN.length / 2));
  await expect(page.locator('#models-error')).toContainText('cut.json was not imported');
  await expect(page.locator('#models-error')).toContainText('Nothing was changed');
  await importText(page, 'future.json', JSON.stringify({ ...JSON.parse(BUILTIN), version: 99 }));
  await expect(page.locator('#models-error')).toContainText(/newer lipsurf \(version 99\)/);
  await importText(page, 'nan.json', BUILTIN.replace(/"jaw": ?[0-9.]+/, '"jaw": NaN'));
  await expect(page.locator('#models-error')).toContainText('nan.json was not imported');
  await expect(page.locator('#models-error')).toContainText('NaN and Infinity are not numbers in JSON');
  await expect(savedList(page)).toHaveCount(0);

  const markup = '<img src=x onerror="window.__owned=1">Voice';
  await importText(page, 'ok.json', withName(markup));
  await expect(page.locator('#models-status')).toContainText('Imported');
  await expect(savedList(page)).toHaveCount(1);
  await expect(savedList(page).locator('.name')).toHaveText(markup);
  expect(await page.evaluate(() => (window as unknown as { __owned?: number }).__owned)).toBeUndefined();
  await expect(page.locator('#models img')).toHaveCount(0);

  // Exported files read back to the same record.
  const download = page.waitForEvent('download');
  await page.getByRole('button', { name: `Export ${markup}` }).click();
  const exported = readFileSync(await (await download).path(), 'utf8');
  await page.reload();
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 20_000 });
  await importText(page, 'again.json', exported);
  await expect(savedList(page)).toHaveCount(2);
  const jsons = (await page.evaluate(() => window.__lipsurfModels!.list())).models.map((m) => m.json);
  expect(jsons[0]).toBe(exported);
  expect(jsons[1]).toBe(exported);

  // Rename and delete.
  await page.getByRole('button', { name: `Rename ${markup}` }).first().click();
  await page.getByLabel(`New name for ${markup}`).fill('Renamed');
  await page.getByRole('button', { name: `Save the new name of ${markup}` }).click();
  await expect(savedList(page).locator('.name', { hasText: 'Renamed' })).toHaveCount(1);
  await page.getByRole('button', { name: 'Delete Renamed' }).click();
  await expect(savedList(page)).toHaveCount(1);
});

test('a page killed mid-save leaves no half-written model, and the earlier models survive', async ({ page, context }) => {
  await openTrain(page);
  await page.evaluate((json) => window.__lipsurfModels!.save('Earlier', json), withName('Earlier'));
  // A large document (long provenance notes) so the save takes a while, then the tab is closed
  // while its saves are in flight (its document and its IndexedDB connection go away).
  const big = JSON.stringify({
    ...JSON.parse(BUILTIN),
    provenance: { ...JSON.parse(BUILTIN).provenance, notes: Array.from({ length: 2000 }, (_, i) => `note ${i} `.repeat(60)) },
  });
  let outcomes = 0;
  for (let round = 0; round < 3; round++) {
    const tab = await context.newPage();
    await openTrain(tab);
    await tab.evaluate((json) => {
      for (let i = 0; i < 4; i++) void window.__lipsurfModels!.save(`Big ${i}`, json);
    }, big);
    await tab.waitForTimeout(5 + 40 * round);
    await tab.close({ runBeforeUnload: false });
    outcomes++;
  }
  await page.reload();
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 20_000 });
  const { models, quarantined } = await page.evaluate(() => window.__lipsurfModels!.list());
  expect(quarantined).toEqual([]);
  expect(models.some((m) => m.name === 'Earlier')).toBe(true);
  for (const m of models) {
    expect(() => JSON.parse(m.json)).not.toThrow();
    if (m.name.startsWith('Big')) expect(m.json.length).toBeGreaterThan(big.length - 100);
  }
  console.log(`kill during save: ${outcomes} tabs closed mid-save, ${models.length - 1} big models committed whole, 0 partial, 0 quarantined; the earlier model survived`);
});

test('two tabs saving at once both survive, and each sees the other’s change', async ({ page, context }) => {
  await openTrain(page);
  const other = await context.newPage();
  await openTrain(other);
  await Promise.all(
    [page, other].map((p, t) =>
      p.evaluate(
        async ({ json, t }) => {
          await Promise.all(Array.from({ length: 5 }, (_, i) => window.__lipsurfModels!.save(`Tab ${t} model ${i}`, json)));
        },
        { json: withName('x'), t },
      ),
    ),
  );
  await expect(savedList(page)).toHaveCount(10);
  await expect(savedList(other)).toHaveCount(10);
});

test('a damaged stored record is quarantined and reported; the others still load', async ({ page }) => {
  await openTrain(page);
  await page.evaluate((json) => window.__lipsurfModels!.save('Good one', json), withName('Good one'));
  await page.evaluate(
    () =>
      new Promise<void>((resolve, reject) => {
        const open = indexedDB.open('lipsurf');
        open.onsuccess = () => {
          const tx = open.result.transaction('models', 'readwrite');
          tx.objectStore('models').put({ id: 'broken', name: 'Broken one', savedAt_ms: 1, json: '{"format":"lipsurf-model"', sha256: '00' });
          tx.oncomplete = () => resolve();
          tx.onerror = () => reject(tx.error);
        };
      }),
  );
  await page.reload();
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle', { timeout: 20_000 });
  await expect(page.locator('#quarantine')).toBeVisible();
  await expect(page.getByRole('list', { name: 'Damaged models' })).toContainText('Broken one');
  await expect(page.getByRole('list', { name: 'Damaged models' })).toContainText('checksum');
  await expect(savedList(page)).toHaveCount(1);
  await expect(savedList(page).locator('.name')).toHaveText('Good one');
  // Kept in quarantine across reloads until the user discards it.
  await page.reload();
  await expect(page.getByRole('list', { name: 'Damaged models' })).toContainText('Broken one');
  await page.getByRole('button', { name: 'Discard the damaged record Broken one' }).click();
  await expect(page.locator('#quarantine')).toBeHidden();
});
