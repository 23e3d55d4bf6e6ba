// The views of issue 6 in the real page: the moment plane (clusters, triangulation, R, the
// track, the current pulse), the four predictor-surface heat maps and the timeline show the
// data — checked by pixel statistics against the empty state — and match screenshot goldens
// within a tolerance.
//
// The goldens live in tests/e2e/views.spec.ts-snapshots/ and were made on this machine
// (Debian Chromium, headless, device pixel ratio 1). After a deliberate change of a view,
// regenerate them with
//
//   npx playwright test --project e2e tests/e2e/views.spec.ts --update-snapshots
//
// (after `npm run build` or `node scripts/test.mjs --from vite-build` so dist/ is current)
// and look at the new pictures before committing them.

import { expect, test, type Locator, type Page } from '@playwright/test';
import { analyzeFile, ARCTIC, openApp } from './support.ts';

/** Pixel counts of a canvas by colour class (on the canvas' backing store). */
interface PixelStats {
  /** Not white and not the near-white plot background. */
  inked: number;
  /** The track's red-orange (the moment plane draws nothing else in it). */
  track: number;
  /** The current-pulse marker's yellow. */
  marker: number;
  /** Clearly bluish and clearly reddish pixels (the two ends of the heat scale). */
  blue: number;
  red: number;
  /** Dark pixels (waveform, text, axes). */
  dark: number;
}

async function pixelStats(canvas: Locator): Promise<PixelStats> {
  return canvas.evaluate((el: HTMLCanvasElement) => {
    const { data } = el.getContext('2d')!.getImageData(0, 0, el.width, el.height);
    const s = { inked: 0, track: 0, marker: 0, blue: 0, red: 0, dark: 0 };
    for (let i = 0; i < data.length; i += 4) {
      const r = data[i]!;
      const g = data[i + 1]!;
      const b = data[i + 2]!;
      if (r < 240 || g < 240 || b < 240) s.inked++;
      if (r > 150 && g < 120 && b < 110) s.track++;
      if (r > 230 && g > 190 && b < 60) s.marker++;
      if (b > r + 60) s.blue++;
      if (r > b + 60) s.red++;
      if (r + g + b < 250) s.dark++;
    }
    return s;
  });
}

/** Waits until `predicate` holds for the canvas' statistics (views redraw on the next frame). */
async function waitForStats(canvas: Locator, predicate: (s: PixelStats) => boolean): Promise<PixelStats> {
  let last: PixelStats | null = null;
  await expect
    .poll(async () => {
      last = await pixelStats(canvas);
      return predicate(last);
    }, { timeout: 10_000 })
    .toBe(true);
  return last!;
}

function views(page: Page) {
  return {
    plane: page.getByRole('img', { name: 'Moment plane' }),
    timeline: page.getByRole('img', { name: 'Timeline' }),
    maps: ['Jaw', 'Flare', 'Edges', 'Corners'].map((p) => page.getByRole('img', { name: `${p} surface` })),
  };
}

test('the views show the model before a file, and the file after analysis', async ({ page }) => {
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await openApp(page);
  const { plane, timeline, maps } = views(page);

  // Before any file: the model is drawn (clusters and triangulation), no track yet.
  const planeEmpty = await waitForStats(plane, (s) => s.inked > 20_000);
  expect(planeEmpty.track).toBeLessThan(50);
  // Each heat map spans both ends of the scale over R (every parameter of Table 1 has
  // positive and negative or zero values; at least one end is strongly present).
  for (const map of maps) {
    const s = await waitForStats(map, (x) => x.blue + x.red > 2_000);
    expect(s.inked).toBeGreaterThan(20_000);
  }
  const timelineEmpty = await pixelStats(timeline);

  await analyzeFile(page, ARCTIC);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');

  const pulses = Number(await page.getByTestId('pulse-count').textContent());
  const planeFull = await waitForStats(plane, (s) => s.track > pulses);
  expect(planeFull.inked).toBeGreaterThan(planeEmpty.inked);
  const timelineFull = await waitForStats(timeline, (s) => s.dark > timelineEmpty.dark + 2_000);
  expect(timelineFull.inked).toBeGreaterThan(timelineEmpty.inked + 10_000);
  // Screen readers hear what each view holds.
  await expect(timeline).toHaveAttribute('aria-description', /^4\.00 s: waveform, [1-9]\d* segments/);
  await expect(plane).toHaveAttribute('aria-description', new RegExp(`${pulses} pulses of the file`));
  await expect(maps[0]!).toHaveAttribute('aria-description', new RegExp(`jaw surface .*${pulses} pulses`));
  // The heat maps carry the track on top: more dark pixels than without it.
  for (const map of maps) await waitForStats(map, (s) => s.dark > 300);

  // Seeking by click on the timeline moves the playhead and highlights the pulse then sounding.
  const box = (await timeline.boundingBox())!;
  const last = await page.evaluate(() => window.__lipsurf?.last?.analysis.pulses.t_s.length ?? 0);
  expect(last).toBe(pulses);
  // The middle of the longest voiced run: a pulse is sounding there for sure.
  const t = await page.evaluate(() => {
    const p = window.__lipsurf!.last!.analysis.pulses;
    let best = { start: 0, length: 0 };
    let start = 0;
    for (let i = 1; i <= p.t_s.length; i++) {
      if (i === p.t_s.length || p.t_s[i]! - p.t_s[i - 1]! > 2 * p.period_s[i - 1]!) {
        if (i - start > best.length) best = { start, length: i - start };
        start = i;
      }
    }
    const mid = best.start + Math.floor(best.length / 2);
    return { t_s: p.t_s[mid]! + 0.25 * p.period_s[mid]!, duration_s: window.__lipsurf!.last!.analysis.duration_s };
  });
  // The timeline's plotting area starts 64 px in and ends 12 px before the right edge
  // (TIMELINE_MARGINS in web/ui/views/timelineView.ts), inside a 1 px border.
  const x = 1 + 64 + (t.t_s / t.duration_s) * (box.width - 2 - 64 - 12);
  const xAt = (t_s: number) => 1 + 64 + (t_s / t.duration_s) * (box.width - 2 - 64 - 12);
  // In the leading silence no pulse sounds: no marker anywhere.
  const firstPulse = await page.evaluate(() => window.__lipsurf!.last!.analysis.pulses.t_s[0]!);
  expect(firstPulse).toBeGreaterThan(0.2);
  await timeline.click({ position: { x: xAt(firstPulse / 2), y: box.height / 2 } });
  await waitForStats(plane, (s) => s.marker === 0);
  await timeline.click({ position: { x, y: box.height / 2 } });
  await waitForStats(plane, (s) => s.marker > 20);
  for (const map of maps) await waitForStats(map, (s) => s.marker > 10);

  // Hovering a track point shows its time and values (drawn on the canvas: more dark ink).
  const before = await pixelStats(plane);
  // The current marker sits on a track point: point at it.
  const marker = await plane.evaluate((el: HTMLCanvasElement) => {
    const { data, width } = el.getContext('2d')!.getImageData(0, 0, el.width, el.height);
    let sx = 0;
    let sy = 0;
    let n = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i]! > 230 && data[i + 1]! > 190 && data[i + 2]! < 60) {
        sx += (i / 4) % width;
        sy += Math.floor(i / 4 / width);
        n++;
      }
    }
    const ratio = el.width / el.clientWidth;
    return { x: sx / n / ratio, y: sy / n / ratio };
  });
  // (hover scrolls the plane into view; positions are in CSS pixels from its border box)
  await plane.hover({ position: { x: marker.x + 1, y: marker.y + 1 } });
  await waitForStats(plane, (s) => s.dark > before.dark + 100);
  await page.mouse.move(0, 0);

  expect(errors).toEqual([]);
});

const GOLDEN = { maxDiffPixelRatio: 0.02, animations: 'disabled' } as const;

test('screenshot goldens of the model views before a file', async ({ page }) => {
  // The model alone: clusters, labels, triangulation, R and the surfaces. Independent of
  // the analysis and the timeline settings, so these change only when a view or the
  // built-in model does.
  await page.setViewportSize({ width: 1000, height: 2200 });
  await openApp(page);
  const { plane, maps } = views(page);
  await waitForStats(plane, (s) => s.inked > 20_000);
  for (const map of maps) await waitForStats(map, (s) => s.blue + s.red > 2_000);
  await page.mouse.move(0, 0);
  await expect(plane).toHaveScreenshot('model-plane.png', GOLDEN);
  await expect(maps[0]!).toHaveScreenshot('model-jaw-surface.png', GOLDEN);
  await expect(maps[2]!).toHaveScreenshot('model-edges-surface.png', GOLDEN);
});

test('screenshot goldens of the views after analysing a fixture', async ({ page }) => {
  // These also depend on the analysis and the timeline the page builds (its settings):
  // regenerate them when those change on purpose. They were made with the playback flow
  // (web/ui/flow.ts), which analyses with the model's own settings and builds the timeline;
  // a page without it draws another track and no curves.
  await page.setViewportSize({ width: 1000, height: 2200 });
  await openApp(page);
  const hasFlow = await page.evaluate(() => 'flow' in (window.__lipsurf ?? {}));
  test.skip(!hasFlow, 'the page has no playback flow (web/ui/flow.ts) yet');
  const { plane, timeline, maps } = views(page);
  await analyzeFile(page, ARCTIC);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await waitForStats(plane, (s) => s.track > 100);
  await waitForStats(timeline, (s) => s.dark > 2_000);
  await page.mouse.move(0, 0);
  await expect(plane).toHaveScreenshot('moment-plane.png', GOLDEN);
  await expect(timeline).toHaveScreenshot('timeline.png', GOLDEN);
  await expect(maps[3]!).toHaveScreenshot('corners-surface.png', GOLDEN);
});

test('the views follow a change of the device pixel ratio (another screen) without a resize', async ({ page }) => {
  await page.setViewportSize({ width: 1000, height: 2200 });
  await openApp(page);
  const { plane, timeline, maps } = views(page);
  await analyzeFile(page, ARCTIC);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await waitForStats(plane, (s) => s.track > 100);
  const canvases = [plane, timeline, ...maps, page.locator('#readout-view')];
  const sizes = () =>
    Promise.all(canvases.map((c) => c.evaluate((el: HTMLCanvasElement) => [el.width, el.clientWidth, el.clientHeight])));
  const before = await sizes();
  for (const [px, css] of before) expect(px).toBe(css);
  // A screen of twice the density. (Chromium's emulation re-evaluates the media queries
  // only when the window's size changes too, so the window grows taller; the page's
  // columns, and so the canvases' CSS sizes, stay as they are: no canvas is resized.)
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Emulation.setDeviceMetricsOverride', { width: 1000, height: 2300, deviceScaleFactor: 2, mobile: false });
  expect(await page.evaluate(() => window.devicePixelRatio)).toBe(2);
  await expect
    .poll(async () => (await sizes()).map(([px, w, h]) => [Math.round((px! / w!) * 10) / 10, w, h]), { timeout: 5_000 })
    .toEqual(before.map(([, w, h]) => [2, w, h]));
  // Still drawn after the re-size: the track and the curves are on the sharper canvases too.
  await waitForStats(plane, (s) => s.track > 100);
  await waitForStats(timeline, (s) => s.dark > 2_000);
});

test('the readout draws its text on its canvas once a file is analysed', async ({ page }) => {
  await openApp(page);
  await analyzeFile(page, ARCTIC);
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  const readout = page.locator('#readout-view');
  await expect(page.locator('#readout')).toHaveText(/^0\.000 s · jaw /);
  // The text's pixels (the canvas is transparent around them), on as many rows as it needs.
  const inked = () =>
    readout.evaluate((el: HTMLCanvasElement) => {
      const { data } = el.getContext('2d')!.getImageData(0, 0, el.width, el.height);
      let n = 0;
      for (let i = 3; i < data.length; i += 4) if (data[i]! > 128) n++;
      return n;
    });
  await expect.poll(inked, { timeout: 5_000 }).toBeGreaterThan(300);
  const box = await readout.evaluate((el: HTMLCanvasElement) => [el.height, el.clientHeight]);
  expect(box[0]).toBe(box[1]);
});
