// Memory for a 1-hour file in Chromium (issue 8): a mono 16 kHz WAV of real speech is dropped
// on the Animate page, and the page's JS heap (CDP Performance metrics), the analysis worker's
// JS heap and ArrayBuffer storage (CDP Runtime.getHeapUsage in a session attached to the worker
// target), its WASM memory (its linear memories' size, read through Playwright's handle on the
// worker; a memory never shrinks, so the value after is its peak) and the browser's resident
// memory (all its processes) are read before the drop, every 100 ms until the analysis is done
// (for the peaks) and after. A worker busy in one long WASM call answers only when it returns,
// so its peaks are those seen between calls. Writes memory-bench.json next to LIPSURF_BENCH_OUT.

import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { expect, test, type CDPSession } from '@playwright/test';
import { ARCTIC, openApp, wavHeader } from '../e2e/support.ts';

const MINUTES = 60;
const RATE_HZ = 16_000;

/** The arctic clip repeated to `minutes` of mono 16-bit PCM at 16 kHz. */
function hourWav(minutes: number): Buffer {
  const clip = readFileSync(ARCTIC).subarray(44);
  const dataBytes = RATE_HZ * 60 * minutes * 2;
  const out = Buffer.alloc(44 + dataBytes);
  wavHeader(RATE_HZ, dataBytes).copy(out);
  for (let at = 44; at < out.length; at += clip.length) clip.copy(out, at, 0, Math.min(clip.length, out.length - at));
  return out;
}

/** Resident memory of every running Chromium process, in MiB. */
function chromiumRssMiB(): number {
  try {
    const out = execFileSync('ps', ['-C', 'chromium', '-o', 'rss='], { encoding: 'utf8' });
    return out.split('\n').reduce((sum, line) => sum + (Number(line.trim()) || 0), 0) / 1024;
  } catch {
    return NaN;
  }
}

interface WorkerHeap {
  usedMiB: number;
  /** Backing stores of the worker's ArrayBuffers (its WASM memory is not among them). */
  arrayBuffersMiB: number;
}

/**
 * A reader of the analysis worker's heap: `cdp` auto-attaches to the page's workers (the
 * protocol's non-flattened sessions, whose messages travel inside Target.* messages).
 */
async function workerHeapReader(cdp: CDPSession): Promise<() => Promise<WorkerHeap>> {
  let sessionId = '';
  cdp.on('Target.attachedToTarget', (e) => {
    if (e.targetInfo.type === 'worker' && e.targetInfo.url.includes('lipsurf.worker')) sessionId = e.sessionId;
  });
  let nextId = 1;
  const waiting = new Map<number, (result: { usedSize: number; backingStorageSize?: number }) => void>();
  cdp.on('Target.receivedMessageFromTarget', (e) => {
    const reply = JSON.parse(e.message) as { id?: number; result?: { usedSize: number; backingStorageSize?: number } };
    if (reply.id !== undefined && reply.result) waiting.get(reply.id)?.(reply.result);
  });
  await cdp.send('Target.setAutoAttach', { autoAttach: true, waitForDebuggerOnStart: false, flatten: false });
  await expect.poll(() => sessionId, { message: 'the analysis worker is attached' }).not.toBe('');
  return async () => {
    const id = nextId++;
    const result = new Promise<{ usedSize: number; backingStorageSize?: number }>((resolve) => waiting.set(id, resolve));
    await cdp.send('Target.sendMessageToTarget', { sessionId, message: JSON.stringify({ id, method: 'Runtime.getHeapUsage' }) });
    const r = await result;
    waiting.delete(id);
    return { usedMiB: r.usedSize / 2 ** 20, arrayBuffersMiB: (r.backingStorageSize ?? NaN) / 2 ** 20 };
  };
}

test('a 1-hour file: JS heap and browser memory', async ({ page }) => {
  test.setTimeout(170_000);
  const wav = hourWav(MINUTES);
  // In parts: the DevTools pipe refuses a single message over 100 MiB.
  const PART = 16 * 2 ** 20;
  const parts = Math.ceil(wav.length / PART);
  await page.route('**/__hour/part-*', (route) => {
    const k = Number(new URL(route.request().url()).pathname.split('-').pop());
    return route.fulfill({ status: 200, contentType: 'application/octet-stream', body: wav.subarray(k * PART, (k + 1) * PART) });
  });
  await openApp(page);
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Performance.enable');
  const heap = async () => {
    const { metrics } = await cdp.send('Performance.getMetrics');
    const get = (name: string) => (metrics.find((m) => m.name === name)?.value ?? NaN) / 2 ** 20;
    return { used: get('JSHeapUsedSize'), total: get('JSHeapTotalSize') };
  };
  await page.evaluate(async (parts) => {
    const blobs: Blob[] = [];
    for (let k = 0; k < parts; k++) blobs.push(await (await fetch(`/__hour/part-${k}`)).blob());
    const dt = new DataTransfer();
    dt.items.add(new File(blobs, 'one-hour.wav', { type: 'audio/wav' }));
    (window as unknown as { __hourDrop: DataTransfer }).__hourDrop = dt;
  }, parts);
  const worker = page.workers().find((w) => w.url().includes('lipsurf.worker'));
  expect(worker, 'the analysis worker runs').toBeTruthy();
  const wasmMiB = async () =>
    (await worker!.evaluate(() => (self as unknown as { __lipsurfWasmBytes: () => number }).__lipsurfWasmBytes())) / 2 ** 20;
  const workerHeap = await workerHeapReader(await page.context().newCDPSession(page));
  const before = { heap: await heap(), rss: chromiumRssMiB(), wasm: await wasmMiB(), worker: await workerHeap() };
  let peakRss = before.rss;
  let peakHeap = before.heap.used;
  const peakWorker = { ...before.worker };
  let sampling = true;
  const pause = () => new Promise((r) => setTimeout(r, 100));
  const sampler = (async () => {
    while (sampling) {
      peakRss = Math.max(peakRss, chromiumRssMiB());
      peakHeap = Math.max(peakHeap, (await heap()).used);
      await pause();
    }
  })();
  // Its own loop: the worker may answer late, and the page's figures must not wait for it.
  const workerSampler = (async () => {
    while (sampling) {
      const w = await workerHeap();
      peakWorker.usedMiB = Math.max(peakWorker.usedMiB, w.usedMiB);
      peakWorker.arrayBuffersMiB = Math.max(peakWorker.arrayBuffersMiB, w.arrayBuffersMiB);
      await pause();
    }
  })();
  const t0 = Date.now();
  await page.evaluate(() => {
    const dt = (window as unknown as { __hourDrop: DataTransfer }).__hourDrop;
    document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  });
  await expect(page.locator('#app')).toHaveAttribute('data-state', /^(done|error)$/, { timeout: 150_000 });
  const seconds = (Date.now() - t0) / 1000;
  sampling = false;
  await sampler;
  await workerSampler;
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'done');
  await expect(page.locator('#result-duration')).toHaveText(`${(MINUTES * 60).toFixed(3)} s at ${RATE_HZ} Hz`);
  const after = { heap: await heap(), rss: chromiumRssMiB(), wasm: await wasmMiB(), worker: await workerHeap() };
  const result = {
    minutes: MINUTES,
    rate_hz: RATE_HZ,
    file_mib: wav.length / 2 ** 20,
    drop_to_done_s: seconds,
    js_heap_used_mib: { before: before.heap.used, peak: peakHeap, after: after.heap.used },
    chromium_rss_mib: { before: before.rss, peak: peakRss, after: after.rss },
    worker_js_heap_used_mib: { before: before.worker.usedMiB, peak: peakWorker.usedMiB, after: after.worker.usedMiB },
    worker_array_buffers_mib: {
      before: before.worker.arrayBuffersMiB,
      peak: peakWorker.arrayBuffersMiB,
      after: after.worker.arrayBuffersMiB,
    },
    worker_wasm_mib: { before: before.wasm, after: after.wasm },
  };
  console.log(`1-hour file: ${JSON.stringify(result)}`);
  const output = process.env['LIPSURF_BENCH_OUT'];
  if (output) writeFileSync(join(dirname(output), 'memory-bench.json'), JSON.stringify(result, null, 2));
});
