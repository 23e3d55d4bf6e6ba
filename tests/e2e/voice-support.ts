// Shared by the Train, Live and models specs: Chromium launched with a WAV file as its
// microphone (one launch per file: the fake capture device reads one file per browser), in a
// persistent profile so IndexedDB survives from one launch to the next.

import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium, expect, type BrowserContext, type Page } from '@playwright/test';
import config, { CHROMIUM_ARGS } from '../../playwright.config.ts';
import { cliBinary, fixture } from './support.ts';

export const VOICE = 'en-us+m1';
export const SOUNDS = [
  ['aa', 'calm'],
  ['ee', 'team'],
  ['oo', 'zoom'],
  ['ey', 'name'],
  ['ae', 'jam'],
  ['o', 'foam'],
  ['z', 'easy'],
  ['zh', 'pleasure'],
] as const;

export const soundFixture = (sound: string, voice = VOICE) => fixture(`voices/${voice}/${sound}_sus-a.wav`);

const chromiumPath = (config.use?.launchOptions?.executablePath as string | undefined) ?? '/usr/bin/chromium';

export function profileDir(): { dir: string; remove: () => void } {
  const dir = mkdtempSync(join(tmpdir(), 'lipsurf-profile-'));
  return { dir, remove: () => rmSync(dir, { recursive: true, force: true }) };
}

/**
 * A browser whose microphone plays `wav` in a loop. `grant: false` leaves out the flag that
 * accepts the permission prompt, so getUserMedia is refused as when a user clicks "Block".
 */
export async function launchWithMic(
  profile: string,
  baseURL: string,
  wav: string | null,
  grant = true,
): Promise<BrowserContext> {
  const args = [...CHROMIUM_ARGS, '--use-fake-device-for-media-stream'];
  if (grant) args.push('--use-fake-ui-for-media-stream');
  if (wav) args.push(`--use-file-for-fake-audio-capture=${wav}`);
  return chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    args,
    baseURL,
  });
}

/**
 * A browser with no capture device at all: without the fake-device flag Chromium looks for
 * real ones, and a container or a server has none, so getUserMedia fails with NotFoundError
 * as on a computer with no microphone. The prompt is still accepted (fake UI), so the failure
 * is the device's, not the permission's. `hasAudioInput` tells whether this machine has one.
 */
export async function launchWithoutMic(profile: string, baseURL: string): Promise<BrowserContext> {
  return chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    args: [...CHROMIUM_ARGS, '--use-fake-ui-for-media-stream'],
    baseURL,
  });
}

export async function hasAudioInput(page: Page): Promise<boolean> {
  return page.evaluate(async () => (await navigator.mediaDevices.enumerateDevices()).some((d) => d.kind === 'audioinput'));
}

/**
 * Unplugs the microphone from outside the page: kills (by its process id) the audio service
 * process of the Chromium whose profile is `profile`. Every capture stream of that browser
 * fails as when a USB microphone is pulled, and its tracks end ('ended' fires, readyState
 * 'ended'); the browser starts the service again when a page next asks for a microphone.
 * Returns the id killed.
 */
export function unplugMicrophone(profile: string): number {
  const victims: number[] = [];
  for (const entry of readdirSync('/proc')) {
    if (!/^\d+$/.test(entry)) continue;
    let command: string;
    try {
      // Chromium rewrites its process title, so the arguments may be one space-separated string.
      command = ` ${readFileSync(`/proc/${entry}/cmdline`, 'utf8').replaceAll('\0', ' ')} `;
    } catch {
      continue; // the process ended meanwhile
    }
    if (command.includes(` --user-data-dir=${profile} `) && command.includes(' --utility-sub-type=audio.mojom.AudioService ')) {
      victims.push(Number(entry));
    }
  }
  if (victims.length !== 1) throw new Error(`expected one audio service of the browser on ${profile}, found ${victims.length}`);
  process.kill(victims[0]!, 'SIGKILL');
  return victims[0]!;
}

export async function openPage(context: BrowserContext, path: string): Promise<Page> {
  const page = context.pages()[0] ?? (await context.newPage());
  await page.goto(path);
  await expect(page.locator('#app')).toHaveAttribute('data-state', /^(idle|error)$/, { timeout: 20_000 });
  await expect(page.locator('#app')).toHaveAttribute('data-state', 'idle');
  return page;
}

/** `lipsurf` with arguments; stdout as text. */
export function cli(args: string[]): string {
  return execFileSync(cliBinary(), args, { encoding: 'utf8', maxBuffer: 256 * 1024 * 1024 });
}

export function writeTemp(dir: string, name: string, bytes: Buffer | string): string {
  const path = join(dir, name);
  writeFileSync(path, bytes);
  return path;
}

/**
 * Deep equality with numbers equal to `relative` of their size: the browser runs the core as
 * WebAssembly, whose floating-point library functions (exp, ln, powf…) round differently from
 * the native ones in the last bits.
 */
export function expectClose(actual: unknown, expected: unknown, relative = 1e-6, path = '$'): void {
  if (typeof expected === 'number') {
    expect(typeof actual, path).toBe('number');
    const a = actual as number;
    expect(Math.abs(a - expected), `${path}: ${a} vs ${expected}`).toBeLessThanOrEqual(relative * Math.max(1, Math.abs(expected)));
  } else if (Array.isArray(expected)) {
    expect(Array.isArray(actual), path).toBe(true);
    expect((actual as unknown[]).length, `${path}.length`).toBe(expected.length);
    expected.forEach((e, i) => expectClose((actual as unknown[])[i], e, relative, `${path}[${i}]`));
  } else if (expected && typeof expected === 'object') {
    expect(Object.keys(actual as object).sort(), path).toEqual(Object.keys(expected).sort());
    for (const [k, e] of Object.entries(expected)) expectClose((actual as Record<string, unknown>)[k], e, relative, `${path}.${k}`);
  } else {
    expect(actual, path).toEqual(expected);
  }
}
