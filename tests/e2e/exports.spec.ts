// Exports: every format downloads under a sensible name and parses; the video holds a video
// and an audio track and lasts as long as the audio (±1 frame).

import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { ARCTIC, fixture, openApp } from './support.ts';
import { dropFile, settled, shownTimeline, guardThePage } from './drop-helpers.ts';

guardThePage();

async function exportAs(page: Page, format: string, downloads = 1) {
  const waits = Array.from({ length: downloads }, (_, i) =>
    page.waitForEvent('download', { predicate: () => true, timeout: 20_000 }).then((d) => ({ i, d })),
  );
  const seen: { name: string; bytes: Buffer }[] = [];
  const collected = new Promise<void>((resolve) => {
    page.on('download', async (d) => {
      const path = await d.path();
      seen.push({ name: d.suggestedFilename(), bytes: readFileSync(path) });
      if (seen.length === downloads) resolve();
    });
  });
  await page.getByLabel('Export format').selectOption(format);
  await page.getByRole('button', { name: 'Export' }).click();
  await Promise.all(waits);
  await collected;
  page.removeAllListeners('download');
  return seen;
}

test('every text export and the sprite sheet download and parse', async ({ page }) => {
  await openApp(page);
  await dropFile(page, ARCTIC);
  await settled(page);
  const timeline = await shownTimeline(page);
  const frames = timeline.jaw.length;
  expect(frames).toBeGreaterThanOrEqual(120);

  const [json] = await exportAs(page, 'json');
  expect(json!.name).toBe('arctic_a0007.timeline.json');
  const doc = JSON.parse(json!.bytes.toString('utf8'));
  expect(doc.format).toBe('lipsurf-timeline');
  expect(doc.fps).toBe(30);
  expect(doc.frames).toHaveLength(frames);
  expect(doc.pulses.length).toBeGreaterThan(100);
  expect(doc.frames[40].jaw).toBeCloseTo(timeline.jaw[40]!, 3);

  const [csv] = await exportAs(page, 'csv');
  expect(csv!.name).toBe('arctic_a0007.csv');
  const rows = csv!.bytes.toString('utf8').trim().split('\n');
  expect(rows[0]).toBe('t_s,jaw,flare,edges,corners');
  expect(rows).toHaveLength(frames + 1);
  expect(Number(rows[41]!.split(',')[1])).toBeCloseTo(timeline.jaw[40]!, 3);

  const [tsv] = await exportAs(page, 'rhubarb-tsv');
  expect(tsv!.name).toBe('arctic_a0007.tsv');
  const cues = tsv!.bytes.toString('utf8').trim().split('\n').map((l) => l.split('\t'));
  expect(cues.length).toBeGreaterThan(5);
  for (const [t, shape] of cues) {
    expect(Number.isFinite(Number(t))).toBe(true);
    expect(shape).toMatch(/^[A-HX]$/);
  }

  const [rj] = await exportAs(page, 'rhubarb-json');
  expect(rj!.name).toBe('arctic_a0007.rhubarb.json');
  const rhubarb = JSON.parse(rj!.bytes.toString('utf8'));
  expect(rhubarb.metadata.soundFile).toBe('arctic_a0007.wav');
  expect(rhubarb.mouthCues.length).toBe(cues.length - 1);

  const [xml] = await exportAs(page, 'rhubarb-xml');
  expect(xml!.name).toBe('arctic_a0007.xml');
  const parsed = await page.evaluate((text) => {
    const d = new DOMParser().parseFromString(text, 'application/xml');
    return { error: d.querySelector('parsererror') !== null, cues: d.querySelectorAll('mouthCue').length };
  }, xml!.bytes.toString('utf8'));
  expect(parsed).toEqual({ error: false, cues: rhubarb.mouthCues.length });

  const [dat] = await exportAs(page, 'dat');
  expect(dat!.name).toBe('arctic_a0007.dat');
  expect(dat!.bytes.toString('utf8')).toMatch(/^MohoSwitch1\n/);

  const sheet = await exportAs(page, 'png', 2);
  const png = sheet.find((f) => f.name.endsWith('.png'))!;
  const index = JSON.parse(sheet.find((f) => f.name.endsWith('.json'))!.bytes.toString('utf8'));
  expect(png.name).toBe('arctic_a0007.sheet.png');
  expect(png.bytes.subarray(0, 8)).toEqual(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]));
  expect(png.bytes.readUInt32BE(16)).toBe(index.width_px);
  expect(png.bytes.readUInt32BE(20)).toBe(index.height_px);
  expect(index.frames).toHaveLength(frames);
  expect(index.image).toBe('arctic_a0007.sheet.png');
});

test('the WebM video has a video and an audio track and the audio’s duration', async ({ page }) => {
  test.setTimeout(60_000);
  const file = fixture('voices/en+f2/aa_word-a.wav');
  await openApp(page);
  await dropFile(page, file);
  await settled(page);
  const timeline = await shownTimeline(page);
  await page.getByLabel('Video size').selectOption('128');
  const [video] = await exportAs(page, 'webm');
  expect(video!.name).toBe('aa_word-a.webm');
  const bytes = video!.bytes;
  expect(bytes.readUInt32BE(0)).toBe(0x1a45dfa3); // EBML
  const text = bytes.toString('latin1');
  expect(text).toContain('webm');
  expect(text).toMatch(/V_VP[89]/);
  expect(text).toContain('A_OPUS');
  // The duration as a <video> element reads it (MediaRecorder files state none: seek far to find the end).
  const duration = await page.evaluate(async (base64) => {
    const raw = atob(base64);
    const data = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) data[i] = raw.charCodeAt(i);
    const v = document.createElement('video');
    v.muted = true;
    v.src = URL.createObjectURL(new Blob([data], { type: 'video/webm' }));
    await new Promise((r) => v.addEventListener('loadedmetadata', r, { once: true }));
    if (!Number.isFinite(v.duration)) {
      v.currentTime = 1e7;
      await new Promise((r) => v.addEventListener('durationchange', r, { once: true }));
    }
    return { duration: v.duration, width: v.videoWidth, height: v.videoHeight };
  }, bytes.toString('base64'));
  expect(duration.width).toBe(128);
  expect(duration.height).toBe(128);
  const frame_s = 1 / timeline.fps;
  const encoder = await page.evaluate(() => window.__lipsurf!.flow!.videoEncoder());
  const late_s = (await page.evaluate(() => window.__lipsurf!.flow!.videoStopLate_s())) ?? NaN;
  test.info().annotations.push({
    type: 'video duration',
    description: `${encoder}: ${duration.duration.toFixed(4)} s for ${timeline.duration_s.toFixed(4)} s of audio`,
  });
  if (encoder === 'media-recorder') {
    // The fallback records in real time and cannot promise ±1 frame (it starts and stops late).
    expect(Math.abs(duration.duration - (timeline.duration_s + late_s))).toBeLessThanOrEqual(3 * frame_s);
    return;
  }
  expect(encoder).toBe('webcodecs');
  console.log(`video: ${encoder}, ${duration.duration.toFixed(4)} s for ${timeline.duration_s.toFixed(4)} s of audio at ${timeline.fps} fps`);
  expect(Math.abs(duration.duration - timeline.duration_s)).toBeLessThanOrEqual(frame_s);
  // The blocks themselves: one picture per frame at k / fps, and Opus audio to the end of the sound.
  const blocks = simpleBlocks(bytes);
  const pictures = blocks.filter((b) => b.track === 1);
  const audio = blocks.filter((b) => b.track === 2);
  expect(pictures.length).toBe(Math.ceil(timeline.duration_s * timeline.fps - 1e-9));
  expect(pictures[0]!.key).toBe(true);
  for (const [k, b] of pictures.entries()) expect(Math.abs(b.time_ms - (1000 * k) / timeline.fps)).toBeLessThanOrEqual(1);
  const videoEnd_s = pictures.at(-1)!.time_ms / 1000 + frame_s;
  expect(Math.abs(videoEnd_s - timeline.duration_s)).toBeLessThanOrEqual(frame_s);
  const audioEnd_s = audio.at(-1)!.time_ms / 1000 + 0.02; // 20 ms Opus frames
  expect(Math.abs(audioEnd_s - timeline.duration_s)).toBeLessThanOrEqual(frame_s);
});

/** The SimpleBlocks of a WebM file (track, time in ms, key flag), walking its EBML tree. */
function simpleBlocks(file: Buffer): { track: number; time_ms: number; key: boolean }[] {
  const vint = (at: number, keepMarker: boolean) => {
    const first = file[at]!;
    let length = 1;
    while (length <= 8 && !(first & (0x80 >> (length - 1)))) length++;
    let value = keepMarker ? first : first & (0xff >> length);
    for (let i = 1; i < length; i++) value = value * 256 + file[at + i]!;
    return { value, length };
  };
  const MASTERS = new Set([0x18538067, 0x1f43b675]); // Segment, Cluster
  const out: { track: number; time_ms: number; key: boolean }[] = [];
  const walk = (start: number, end: number, clusterMs: number) => {
    let at = start;
    while (at < end) {
      const id = vint(at, true);
      const size = vint(at + id.length, false);
      const body = at + id.length + size.length;
      if (MASTERS.has(id.value)) walk(body, body + size.value, clusterMs);
      else if (id.value === 0xe7) {
        clusterMs = 0;
        for (let i = 0; i < size.value; i++) clusterMs = clusterMs * 256 + file[body + i]!;
      } else if (id.value === 0xa3) {
        const track = vint(body, false);
        const rel = file.readInt16BE(body + track.length);
        out.push({ track: track.value, time_ms: clusterMs + rel, key: (file[body + track.length + 2]! & 0x80) !== 0 });
      }
      at = body + size.value;
    }
  };
  walk(0, file.length, 0);
  return out;
}
