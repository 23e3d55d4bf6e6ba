// Names a user controls (file names, model names) are shown as text, never as markup; trained
// models saved by the Train page are offered in the Model select; `#take=<id>` opens a take
// from the Live page as if it had been dropped; the pages share one nav.

import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { ARCTIC, openApp } from './support.ts';
import { builtinModelNamed, dropFile, guardThePage, settled } from './drop-helpers.ts';

guardThePage();

const MARKUP = '<img src=x onerror=alert(1)>';

/** Fails the test on any dialog (an alert() from injected markup would open one). */
function noDialogs(page: Page): string[] {
  const seen: string[] = [];
  page.on('dialog', (d) => {
    seen.push(d.message());
    void d.dismiss();
  });
  return seen;
}

async function noInjectedElements(page: Page) {
  expect(await page.locator('main img, main b, select img').count()).toBe(0);
}

test('a file named with markup is shown as text, in the results and in messages', async ({ page }) => {
  const dialogs = noDialogs(page);
  await openApp(page);
  const name = `${MARKUP}.wav`;
  await dropFile(page, { name, type: 'audio/wav', bytes: readFileSync(ARCTIC) });
  await settled(page);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await expect(page.locator('#result-file')).toHaveText(name);
  await expect(page.getByRole('status').first()).toContainText(name);
  // A broken file with such a name: the message names it, as text.
  await dropFile(page, { name: `${MARKUP}.txt`, type: 'text/plain', bytes: Buffer.from('not audio') });
  await settled(page);
  await expect(page.getByRole('alert')).toContainText(`${MARKUP}.txt`);
  await noInjectedElements(page);
  expect(dialogs).toEqual([]);
});

test('trained models appear in the Model select by their names, as text, and are used', async ({ page }) => {
  const dialogs = noDialogs(page);
  await openApp(page);
  await dropFile(page, ARCTIC);
  await settled(page);
  const modelName = `<b onmouseover=alert(1)>my voice</b>`;
  // The Train page saves through the model store; a second tab's save is announced too.
  const id = await page.evaluate(
    ([n, json]) => window.__lipsurf!.stores!.saveModel(n!, json!).then((m) => m.id),
    [modelName, builtinModelNamed(modelName)],
  );
  const select = page.getByLabel('Model', { exact: true });
  const option = select.locator(`option[value="saved:${id}"]`);
  await expect(option).toHaveText(`Trained: ${modelName}`);
  // Right after "Built-in model".
  expect(await select.locator('option').nth(1).getAttribute('value')).toBe(`saved:${id}`);
  await select.selectOption(`saved:${id}`);
  await expect.poll(() => page.evaluate(() => window.__lipsurf!.flow!.modelName())).toBe(modelName);
  await expect(page.getByRole('img', { name: 'Jaw surface' })).toHaveAttribute('aria-description', new RegExp('my voice'));
  await noInjectedElements(page);
  expect(dialogs).toEqual([]);
});

test('index.html#take=<id> opens a stored take as if it had been dropped', async ({ page }) => {
  await openApp(page);
  const bytes = [...readFileSync(ARCTIC)];
  const id = await page.evaluate(
    (b) => window.__lipsurf!.stores!.saveTake(new Uint8Array(b).buffer, 'take 1.wav'),
    bytes,
  );
  await page.goto(`/index.html#take=${id}`);
  await settled(page);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await expect(page.getByTestId('pulse-count')).not.toHaveText('');
  await expect(page.getByRole('button', { name: 'Play' })).toBeEnabled();
  // An id the store does not hold gives a message, not a dead page.
  await page.goto('/index.html#take=no-such-take');
  await expect(page.getByRole('alert')).toContainText('no longer stored');
});

test('the Animate page has the pages nav', async ({ page }) => {
  await openApp(page);
  const nav = page.getByRole('navigation', { name: 'Pages' });
  await expect(nav.getByRole('link', { name: 'Animate' })).toHaveAttribute('aria-current', 'page');
  await expect(nav.getByRole('link', { name: 'Train' })).toHaveAttribute('href', './train.html');
  await expect(nav.getByRole('link', { name: 'Live' })).toHaveAttribute('href', './live.html');
});
