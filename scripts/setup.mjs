#!/usr/bin/env node
// Installs what the build and the tests need and skips what is already there, so `npm start`
// and `npm test` work on a fresh clone of a fresh machine. One line per step.
//
//   node scripts/setup.mjs               everything, Chromium included (tests, benches)
//   node scripts/setup.mjs --no-browser  everything but Chromium (serving the app needs none)
//
// Environment: LIPSURF_CHROMIUM overrides the browser path (default /usr/bin/chromium).
// Uses only Node built-ins: it runs before node_modules exists.

import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, readFileSync, statSync, statfsSync } from 'node:fs';
import { homedir } from 'node:os';
import { delimiter, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = fileURLToPath(new URL('..', import.meta.url));
const WASM_TARGET = 'wasm32-unknown-unknown';
export const DEFAULT_CHROMIUM = '/usr/bin/chromium';

/** Puts cargo's bin folder on PATH for this process and its children (cargo install puts tools there). */
export function withCargoBinOnPath() {
  const bin = join(process.env.CARGO_HOME ?? join(homedir(), '.cargo'), 'bin');
  const parts = (process.env.PATH ?? '').split(delimiter);
  if (!parts.includes(bin)) process.env.PATH = [bin, ...parts].join(delimiter);
}

/** The browser the tests drive: LIPSURF_CHROMIUM if set, else Debian's /usr/bin/chromium. */
export function chromiumPath() {
  return process.env.LIPSURF_CHROMIUM || DEFAULT_CHROMIUM;
}

/** The wasm-bindgen version pinned in Cargo.lock; the CLI must match it exactly. */
export function lockedWasmBindgenVersion() {
  const lock = readFileSync(join(root, 'Cargo.lock'), 'utf8');
  const m = /\[\[package\]\]\s*\nname = "wasm-bindgen"\s*\nversion = "([^"]+)"/.exec(lock);
  if (!m) throw new Error('Cargo.lock has no wasm-bindgen package');
  return m[1];
}

function say(step, what) {
  console.log(`setup: ${step.padEnd(17)} ${what}`);
}

/** stdout of a command, or null when it cannot run or fails. */
function probe(cmd, args) {
  const r = spawnSync(cmd, args, { cwd: root, encoding: 'utf8' });
  return r.status === 0 ? r.stdout.trim() : null;
}

function run(cmd, args, env = process.env) {
  execFileSync(cmd, args, { cwd: root, stdio: 'inherit', env });
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

function mtime(path) {
  return existsSync(path) ? statSync(path).mtimeMs : -Infinity;
}

function npmDeps() {
  const hidden = join(root, 'node_modules', '.package-lock.json');
  const pkg = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8'));
  const wanted = Object.keys({ ...pkg.dependencies, ...pkg.devDependencies });
  const missing = wanted.filter((name) => !existsSync(join(root, 'node_modules', name, 'package.json')));
  const stale =
    mtime(hidden) < mtime(join(root, 'package-lock.json')) || mtime(hidden) < mtime(join(root, 'package.json'));
  if (missing.length === 0 && !stale) {
    say('npm packages', `present (${wanted.length} dev dependencies)`);
    return;
  }
  const why = missing.length > 0 ? `missing ${missing.join(', ')}` : 'package-lock.json changed';
  say('npm packages', `${why}: npm install`);
  run('npm', ['install', '--no-audit', '--no-fund']);
}

function rustTarget() {
  if (probe('cargo', ['--version']) === null) {
    throw new Error('cargo is not installed: install Rust with rustup (https://rustup.rs) and run again');
  }
  const installed = probe('rustup', ['target', 'list', '--installed']);
  if (installed === null) {
    say('rust target', `rustup not found; assuming the toolchain has ${WASM_TARGET}`);
    return;
  }
  if (installed.split('\n').includes(WASM_TARGET)) {
    say('rust target', `${WASM_TARGET} present`);
    return;
  }
  say('rust target', `rustup target add ${WASM_TARGET}`);
  run('rustup', ['target', 'add', WASM_TARGET]);
}

function installerRunning() {
  return probe('pgrep', ['-f', 'cargo install wasm-bindgen']) !== null;
}

async function wasmBindgen() {
  const want = lockedWasmBindgenVersion();
  const have = () => probe('wasm-bindgen', ['--version'])?.split(/\s+/)[1];
  if (have() !== want && installerRunning()) {
    say('wasm-bindgen-cli', `another 'cargo install wasm-bindgen' is running; waiting for it`);
    while (installerRunning()) await sleep(5000);
  }
  const found = have();
  if (found === want) {
    say('wasm-bindgen-cli', `${want} present (matches Cargo.lock)`);
    return;
  }
  say('wasm-bindgen-cli', `${found ? `found ${found}, ` : ''}cargo install wasm-bindgen-cli --version ${want}`);
  run('cargo', ['install', 'wasm-bindgen-cli', '--version', want]);
  if (have() !== want) throw new Error(`wasm-bindgen ${want} still not on PATH after cargo install`);
}

function chromium(required) {
  const path = chromiumPath();
  const overridden = Boolean(process.env.LIPSURF_CHROMIUM);
  const version = () => probe(path, ['--version'])?.split('\n').pop();
  if (existsSync(path)) {
    say('chromium', `${path} present (${version() ?? 'version unknown'})`);
    return;
  }
  if (!required) {
    say('chromium', `${path} missing; not needed to serve the app (npm test installs it)`);
    return;
  }
  if (overridden) {
    throw new Error(`LIPSURF_CHROMIUM=${path} does not exist; point it at a Chromium binary or unset it`);
  }
  const isRoot = typeof process.getuid === 'function' && process.getuid() === 0;
  if (!isRoot || probe('apt-get', ['--version']) === null) {
    throw new Error(
      `Chromium not found at ${path}. Install it (Debian/Ubuntu: sudo apt-get install -y chromium) ` +
        'or set LIPSURF_CHROMIUM to a Chromium binary, then run again.',
    );
  }
  say('chromium', `${path} missing: apt-get update && apt-get install -y chromium`);
  const env = { ...process.env, DEBIAN_FRONTEND: 'noninteractive' };
  run('apt-get', ['update'], env);
  run('apt-get', ['install', '-y', 'chromium'], env);
  if (!existsSync(path)) throw new Error(`apt-get installed chromium but ${path} is still missing`);
  say('chromium', `installed ${version() ?? ''}`);
}

/** A clean `npm test` writes about 2.5 GB (cargo's debug and release builds, two WASM builds). */
const DISK_NEEDED_GB = 4;

/** Says how much disk is free where the builds go, so a full disk is named before cargo fails on it. */
function disk() {
  const s = statfsSync(root);
  const freeGb = (s.bavail * s.bsize) / 1e9;
  const low = freeGb < DISK_NEEDED_GB;
  say('disk', `${freeGb.toFixed(1)} GB free${low ? ` — LOW: a clean build and test run needs about ${DISK_NEEDED_GB} GB` : ''}`);
}

export async function setup({ browser = true } = {}) {
  withCargoBinOnPath();
  disk();
  npmDeps();
  rustTarget();
  await wasmBindgen();
  chromium(browser);
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  setup({ browser: !process.argv.includes('--no-browser') }).catch((e) => {
    console.error(`setup: FAILED: ${e instanceof Error ? e.message : e}`);
    process.exit(1);
  });
}
