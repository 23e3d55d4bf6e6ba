// Issue 5's contract: the browser draws the mouth with the CLI's pixels. Each Table 1 pose is
// rendered by the WASM facade (`MouthRenderer`) in Chromium, passed through a canvas as
// `ImageData`, and compared with the native golden PNG (core/lib/tests/golden/render/) with the
// tolerance of the native golden test. The facade's speed at 256 and 512 px is measured too.
//
// The spec loads the module the WASM build wrote to web/pkg/ under a private path of the page's
// own origin, so it exercises exactly the facade the app ships, without depending on the UI.

import { expect, test } from '@playwright/test';
import { readFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { inflateSync } from 'node:zlib';
import { repoRoot } from './support.ts';

const PRIVATE_PATH = '/__lipsurf_render_test__/';
const GOLDEN_DIR = join(repoRoot, 'core', 'lib', 'tests', 'golden', 'render');
const PKG_DIR = join(repoRoot, 'web', 'pkg');

// The values of Table 1 (core/lib/src/model/sound.rs) and the golden sizes.
const POSES: Record<string, [number, number, number, number]> = {
  silence: [0, 0, 0, 0],
  aa: [1, 0.15, 0, 0],
  ee: [0, -0.75, 1, 0],
  oo: [0.25, 0.75, -1, 1],
  ey: [0.5, -0.75, 0.75, 0],
  ae: [1, -0.75, 1, 0],
  o: [0.5, 0.4, -0.25, 0.5],
  z: [0, -0.1, 0, 0],
  zh: [0, -0.75, -0.1, 0.15],
};
const SIZES = [64, 256];
// Same as core/lib/tests/render_golden.rs.
const CHANNEL_TOLERANCE = 3;
const MAX_DIFFERING = 0.005;

/** Decodes an 8-bit RGBA, non-interlaced PNG (what the renderer writes). */
function readPng(file: string): { width: number; height: number; data: Uint8Array } {
  const buf = readFileSync(file);
  let off = 8;
  let width = 0;
  let height = 0;
  const idat: Buffer[] = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('latin1', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[9] !== 6 || data[12] !== 0) throw new Error(`${file}: not 8-bit RGBA`);
    } else if (type === 'IDAT') {
      idat.push(data);
    }
    off += 12 + len;
  }
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * 4;
  const out = new Uint8Array(stride * height);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)]!;
    const row = y * (stride + 1) + 1;
    for (let x = 0; x < stride; x++) {
      const a = x >= 4 ? out[y * stride + x - 4]! : 0;
      const b = y > 0 ? out[(y - 1) * stride + x]! : 0;
      const c = x >= 4 && y > 0 ? out[(y - 1) * stride + x - 4]! : 0;
      let v = raw[row + x]!;
      if (filter === 1) v += a;
      else if (filter === 2) v += b;
      else if (filter === 3) v += (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c;
        const [pa, pb, pc] = [Math.abs(p - a), Math.abs(p - b), Math.abs(p - c)];
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      out[y * stride + x] = v & 255;
    }
  }
  return { width, height, data: out };
}

test.beforeEach(async ({ page }) => {
  await page.route(`**${PRIVATE_PATH}*`, (route) => {
    const name = basename(new URL(route.request().url()).pathname);
    const contentType = name.endsWith('.wasm') ? 'application/wasm' : 'text/javascript';
    return route.fulfill({ path: join(PKG_DIR, name), contentType });
  });
});

test('the WASM MouthRenderer draws every Table 1 pose with the native golden pixels', async ({ page }) => {
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto('/'); // the app's origin and Content-Security-Policy; its UI is not used
  const rendered = await page.evaluate(
    async ({ base, poses, sizes }) => {
      const moduleUrl: string = `${base}lipsurf_wasm.js`;
      const wasm = await import(moduleUrl);
      await wasm.default({ module_or_path: `${base}lipsurf_wasm_bg.wasm` });
      const out: Record<string, string> = {};
      for (const size of sizes) {
        const mouth = new wasm.MouthRenderer(size);
        const canvas = new OffscreenCanvas(size, size);
        const ctx = canvas.getContext('2d')!;
        for (const [name, p] of Object.entries(poses)) {
          // The path an app takes: pixels → ImageData → canvas, read back from the canvas.
          const pixels: Uint8ClampedArray<ArrayBuffer> = mouth.render(p[0], p[1], p[2], p[3]);
          ctx.putImageData(new ImageData(pixels, size), 0, 0);
          const back = ctx.getImageData(0, 0, size, size).data;
          let s = '';
          for (let i = 0; i < back.length; i += 0x8000) s += String.fromCharCode(...back.subarray(i, i + 0x8000));
          out[`${name}_${size}`] = btoa(s);
        }
        mouth.free();
      }
      return out;
    },
    { base: PRIVATE_PATH, poses: POSES, sizes: SIZES },
  );
  expect(errors).toEqual([]);

  for (const size of SIZES) {
    for (const name of Object.keys(POSES)) {
      const got = Buffer.from(rendered[`${name}_${size}`]!, 'base64');
      const golden = readPng(join(GOLDEN_DIR, `${name}_${size}.png`));
      expect([golden.width, golden.height]).toEqual([size, size]);
      expect(got.length).toBe(golden.data.length);
      let differing = 0;
      let exact = 0;
      for (let i = 0; i < got.length; i += 4) {
        let worst = 0;
        for (let k = 0; k < 4; k++) worst = Math.max(worst, Math.abs(got[i + k]! - golden.data[i + k]!));
        if (worst > CHANNEL_TOLERANCE) differing++;
        if (worst === 0) exact++;
      }
      const n = got.length / 4;
      console.log(`${name} at ${size} px: ${((100 * exact) / n).toFixed(2)} % of pixels identical to the native golden`);
      expect(differing / n, `${name} at ${size} px`).toBeLessThanOrEqual(MAX_DIFFERING);
    }
  }
});

test('the WASM MouthRenderer reports its frame time and refuses bad input without dying', async ({ page }) => {
  await page.goto('/'); // the app's origin and Content-Security-Policy; its UI is not used
  const result = await page.evaluate(
    async ({ base, poses }) => {
      const moduleUrl: string = `${base}lipsurf_wasm.js`;
      const wasm = await import(moduleUrl);
      await wasm.default({ module_or_path: `${base}lipsurf_wasm_bg.wasm` });
      const list = Object.values(poses);
      const medians: Record<string, number> = {};
      for (const size of [256, 512]) {
        const mouth = new wasm.MouthRenderer(size);
        const image = new ImageData(size, size);
        for (let i = 0; i < 30; i++) mouth.render_into(...list[i % list.length]!, image.data);
        const times: number[] = [];
        for (let i = 0; i < 200; i++) {
          const t0 = performance.now();
          mouth.render_into(...list[i % list.length]!, image.data);
          times.push(performance.now() - t0);
        }
        times.sort((a, b) => a - b);
        medians[size] = times[times.length >> 1]!;
        mouth.free();
      }
      const refusals: string[] = [];
      for (const make of [() => new wasm.MouthRenderer(8), () => new wasm.MouthRenderer(64, '{"lipp": 1}')]) {
        try {
          make();
        } catch (e) {
          refusals.push(String((e as Error).message));
        }
      }
      const mouth = new wasm.MouthRenderer(64);
      try {
        mouth.render_into(0, 0, 0, 0, new Uint8ClampedArray(10));
      } catch (e) {
        refusals.push(String((e as Error).message));
      }
      // After the refusals the same instance still draws, and NaN draws the closed mouth.
      const closed: Uint8ClampedArray = mouth.render(0, 0, 0, 0);
      const nan: Uint8ClampedArray = mouth.render(NaN, NaN, NaN, NaN);
      return { medians, refusals, nanIsClosed: closed.every((v, i) => v === nan[i]) };
    },
    { base: PRIVATE_PATH, poses: POSES },
  );
  console.log(`WASM render, median per frame: 256 px ${result.medians[256]!.toFixed(3)} ms, 512 px ${result.medians[512]!.toFixed(3)} ms`);
  // A figure, not an assertion: timings on a shared machine are for benches to report.
  expect(result.medians[256]! > 0 && result.medians[512]! > 0).toBe(true);
  expect(result.refusals).toHaveLength(3);
  expect(result.refusals[0]).toContain('size');
  expect(result.refusals[1]).toContain('lipp');
  expect(result.refusals[2]).toContain('bytes');
  expect(result.nanIsClosed).toBe(true);
});
