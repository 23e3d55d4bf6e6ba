// The Live page through the real microphone path (Chromium's fake capture device playing a
// fixture): /aa/ opens the mouth and the readout tracks the CLI's values for that fixture;
// latency from a sample entering the worklet to the frame that shows it, and dropped quanta
// over a run (LIPSURF_LIVE_RUN_S seconds, 20 by default), are printed; permission denied and
// an unplugged device give a message and a Retry; "Record take" hands a take to the Animate page.

import { expect, test } from '@playwright/test';
import { cli, launchWithMic, openPage, profileDir, soundFixture } from './voice-support.ts';

const RUN_S = Number(process.env['LIPSURF_LIVE_RUN_S'] || 20);

function median(v: number[]): number {
  const s = [...v].sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)]!;
}

function pct(v: number[], q: number): number {
  const s = [...v].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))]!;
}

test('live /aa/: the mouth opens, tracks the CLI, and the latency and dropped quanta are measured', async ({ baseURL }) => {
  test.setTimeout(60_000 + RUN_S * 1000);
  const profile = profileDir();
  const wav = soundFixture('aa');
  const context = await launchWithMic(profile.dir, baseURL!, wav);
  try {
    const page = await openPage(context, '/live.html');
    const app = page.locator('#app');
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(app).toHaveAttribute('data-mic', 'on');
    await expect
      .poll(async () => Number(await page.locator('#readout').getAttribute('data-jaw')), { timeout: 10_000 })
      .toBeGreaterThan(0.3);
    await page.waitForTimeout(RUN_S * 1000);

    const { history, latencies, frames, dropped } = await page.evaluate(() => ({
      history: window.__lipsurfLive!.history(),
      latencies: window.__lipsurfLive!.latencies_ms(),
      frames: window.__lipsurfLive!.frameIntervals_ms(),
      dropped: window.__lipsurfLive!.dropped(),
    }));
    // The CLI's per-pulse values for the same fixture through the same (built-in) model.
    const doc = JSON.parse(cli(['analyze', wav])) as { pulses: { jaw: number; flare: number; edges: number; corners: number }[] };
    const steady = history.filter((h) => h.t_s > 1.0);
    expect(steady.length).toBeGreaterThan(50);
    for (const [i, p] of (['jaw', 'flare', 'edges', 'corners'] as const).entries()) {
      const live = median(steady.map((h) => h.smoothed[i]!));
      const file = median(doc.pulses.map((q) => q[p]));
      console.log(`live ${p}: median ${live.toFixed(3)} (CLI ${file.toFixed(3)})`);
      expect(Math.abs(live - file)).toBeLessThan(0.12);
    }
    const frame = median(frames);
    console.log(
      `live latency sample→drawn frame: median ${median(latencies).toFixed(1)} ms, 95 % ${pct(latencies, 0.95).toFixed(1)} ms, ` +
        `max ${Math.max(...latencies).toFixed(1)} ms over ${latencies.length} pulses; display frame ${frame.toFixed(1)} ms ` +
        `(headless Chromium, fake capture device, 2 busy cores)`,
    );
    console.log(`dropped quanta: ${dropped.dropped} of ${dropped.quanta} in a ${RUN_S} s run`);
    expect(latencies.length).toBeGreaterThan(50);
    await expect(page.getByTestId('latency')).toContainText('median');

    // An unplugged device: a message and a Retry that works; the page still works.
    await page.evaluate(() => window.__lipsurfLive!.unplug());
    await expect(page.getByRole('alert')).toContainText('disconnected');
    await page.getByRole('button', { name: 'Retry' }).click();
    await expect(app).toHaveAttribute('data-mic', 'on');

    // Record take → saved and opened on the Animate page.
    await page.getByRole('button', { name: 'Record take' }).click();
    await expect(app).toHaveAttribute('data-record', 'recording');
    await page.waitForTimeout(1200);
    await page.getByRole('button', { name: 'Stop recording' }).click();
    await page.waitForURL(/index\.html#take=/, { timeout: 10_000 });
    const id = decodeURIComponent(new URL(page.url()).hash.replace('#take=', ''));
    const size = await page.evaluate(
      (id) =>
        new Promise<number>((resolve) => {
          const open = indexedDB.open('lipsurf-takes');
          open.onsuccess = () => {
            const r = open.result.transaction('takes').objectStore('takes').get(id);
            r.onsuccess = () => resolve((r.result as { wav: ArrayBuffer } | undefined)?.wav.byteLength ?? 0);
          };
        }),
      id,
    );
    expect(size).toBeGreaterThan(44 + 4 * 48_000 * 0.8);
  } finally {
    await context.close();
    profile.remove();
  }
});

test('permission denied: a clear message and a Retry, nothing else breaks', async ({ baseURL }) => {
  const profile = profileDir();
  const context = await launchWithMic(profile.dir, baseURL!, soundFixture('aa'), false);
  try {
    const page = await openPage(context, '/live.html');
    await page.getByRole('button', { name: 'Start microphone' }).click();
    await expect(page.getByRole('alert')).toContainText('Microphone access was denied');
    await expect(page.getByRole('button', { name: 'Retry' })).toBeVisible();
    await expect(page.locator('#app')).toHaveAttribute('data-mic', 'denied');
    // The rest of the page still works: the model list and the plane.
    await expect(page.getByLabel('Model')).toBeEnabled();
    await expect(page.getByRole('button', { name: 'Start microphone' })).toBeEnabled();
    await page.getByRole('button', { name: 'Retry' }).click();
    await expect(page.getByRole('alert')).toContainText('Microphone access was denied');
  } finally {
    await context.close();
    profile.remove();
  }
});
