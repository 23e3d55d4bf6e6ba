#!/usr/bin/env node
// Builds the WASM facade (core/wasm) for the browser into web/pkg/:
//   cargo (profile wasm-release: release optimised for size, wasm32, simd128) → wasm-bindgen
//   --target web → wasm-opt (binaryen from npm).
// cargo decides itself whether Rust sources changed; the bindgen and wasm-opt steps are skipped
// when the cargo output, the tool versions and the flags are the same as for the last build.
// Prints the raw and gzipped size of the final module.

import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { fileURLToPath } from 'node:url';
import { withCargoBinOnPath } from './setup.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const targetDir = process.env.CARGO_TARGET_DIR ?? join(root, 'target');
// The root Cargo.toml's [profile.wasm-release]: the first visit downloads and compiles the module.
const PROFILE = 'wasm-release';
const cargoWasm = join(targetDir, 'wasm32-unknown-unknown', PROFILE, 'lipsurf_wasm.wasm');
const outDir = join(root, 'web', 'pkg');
const outName = 'lipsurf_wasm';
const finalWasm = join(outDir, `${outName}_bg.wasm`);
const stampFile = join(outDir, '.build-stamp');
const wasmOpt = join(root, 'node_modules', 'binaryen', 'bin', 'wasm-opt');

// Features every current browser has; rustc emits them for wasm32 by default (simd128 via
// .cargo/config.toml), and wasm-opt must be told it may keep and use them.
const WASM_OPT_FLAGS = [
  '-O3',
  '--enable-simd',
  '--enable-bulk-memory',
  '--enable-nontrapping-float-to-int',
  '--enable-sign-ext',
  '--enable-mutable-globals',
  '--enable-reference-types',
  '--enable-multivalue',
  '--strip-debug',
  '--strip-producers',
];

function run(cmd, args, opts = {}) {
  execFileSync(cmd, args, { cwd: root, stdio: 'inherit', ...opts });
}

function output(cmd, args) {
  return execFileSync(cmd, args, { cwd: root, encoding: 'utf8' }).trim();
}

function probeFails(cmd) {
  try {
    execFileSync(cmd, ['--version'], { stdio: 'ignore' });
    return false;
  } catch {
    return true;
  }
}

/** Size of `path` raw and gzipped (level 9, as a static server would send it). */
export function wasmSizes(path = finalWasm) {
  const bytes = readFileSync(path);
  return { rawBytes: bytes.length, gzipBytes: gzipSync(bytes, { level: 9 }).length };
}

export function formatKiB(bytes) {
  return `${(bytes / 1024).toFixed(1)} KiB`;
}

function main() {
  withCargoBinOnPath();
  if (probeFails('wasm-bindgen')) {
    throw new Error('wasm-bindgen is not installed: run `node scripts/setup.mjs` first');
  }
  if (!existsSync(wasmOpt)) {
    throw new Error('node_modules/binaryen is missing: run `node scripts/setup.mjs` (or `npm install`) first');
  }
  console.log(`build-wasm: cargo build --profile ${PROFILE} --target wasm32-unknown-unknown -p lipsurf-wasm`);
  run('cargo', ['build', '--profile', PROFILE, '--target', 'wasm32-unknown-unknown', '-p', 'lipsurf-wasm']);

  const bindgenVersion = output('wasm-bindgen', ['--version']);
  const optVersion = output(process.execPath, [wasmOpt, '--version']);
  const stamp = createHash('sha256')
    .update(readFileSync(cargoWasm))
    .update(bindgenVersion)
    .update(optVersion)
    .update(WASM_OPT_FLAGS.join(' '))
    .digest('hex');

  const upToDate =
    existsSync(finalWasm) &&
    existsSync(join(outDir, `${outName}.js`)) &&
    existsSync(stampFile) &&
    readFileSync(stampFile, 'utf8') === stamp;
  if (upToDate) {
    console.log('build-wasm: web/pkg is up to date (same cargo output, tools and flags)');
  } else {
    rmSync(outDir, { recursive: true, force: true });
    mkdirSync(outDir, { recursive: true });
    console.log(`build-wasm: ${bindgenVersion} --target web → web/pkg/`);
    run('wasm-bindgen', ['--target', 'web', '--out-dir', outDir, '--out-name', outName, cargoWasm]);
    const before = wasmSizes(finalWasm).rawBytes;
    console.log(`build-wasm: wasm-opt ${WASM_OPT_FLAGS.join(' ')}`);
    run(process.execPath, [wasmOpt, ...WASM_OPT_FLAGS, finalWasm, '-o', finalWasm]);
    console.log(`build-wasm: wasm-opt ${formatKiB(before)} → ${formatKiB(wasmSizes(finalWasm).rawBytes)}`);
    writeFileSync(stampFile, stamp);
  }
  const { rawBytes, gzipBytes } = wasmSizes(finalWasm);
  const sizes = `${rawBytes} bytes (${formatKiB(rawBytes)}), gzip ${gzipBytes} bytes (${formatKiB(gzipBytes)})`;
  console.log(`build-wasm: web/pkg/${outName}_bg.wasm ${sizes}`);
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  try {
    main();
  } catch (e) {
    console.error(`build-wasm: FAILED: ${e instanceof Error ? e.message : e}`);
    process.exit(1);
  }
}
