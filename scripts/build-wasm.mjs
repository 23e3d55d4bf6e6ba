#!/usr/bin/env node
// Builds the WASM facade (core/wasm) for the browser into web/pkg/, twice:
//   lipsurf_wasm       every feature (Train and Live pages; the Animate page's model files,
//                      exports and sprite sheets, fetched when first needed)
//   lipsurf_wasm_lite  without the `full` feature: what the Animate page loads at start-up
// Each: cargo (wasm32, simd128; profiles wasm-release and wasm-lite of the root Cargo.toml) →
// wasm-bindgen --target web → wasm-opt (binaryen from npm).
// cargo decides itself whether Rust sources changed; the bindgen and wasm-opt steps are skipped
// when the cargo output, the tool versions and the flags are the same as for the last build.
// Prints the raw and gzipped size of the final modules.

import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { fileURLToPath } from 'node:url';
import { withCargoBinOnPath } from './setup.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const targetDir = process.env.CARGO_TARGET_DIR ?? join(root, 'target');
const outDir = join(root, 'web', 'pkg');
const wasmOpt = join(root, 'node_modules', 'binaryen', 'bin', 'wasm-opt');

/** The two modules: output name, cargo profile (its own output directory) and feature flags. */
const BUILDS = [
  { outName: 'lipsurf_wasm', profile: 'wasm-release', cargoFlags: [] },
  { outName: 'lipsurf_wasm_lite', profile: 'wasm-lite', cargoFlags: ['--no-default-features'] },
];

/** The final module of a build in web/pkg/. */
export const wasmPath = (outName) => join(outDir, `${outName}_bg.wasm`);
const finalWasm = wasmPath('lipsurf_wasm');

// Features every current browser has; rustc emits them for wasm32 by default (simd128 via
// .cargo/config.toml), and wasm-opt must be told it may keep and use them. -Oz instead of -O3
// saves 0.5 % of the gzipped first-load module (1.4 KB) but costs some 6 % of the analysis'
// CPU time: the size is decided by rustc's output. --low-memory-unused lets wasm-opt fold
// constant offsets into loads and stores (-0.8 KB gzipped, no slower): rustc links wasm32
// modules with the stack first (the low KiB is the far end of the 1 MiB stack) and no address
// comes near 4 GiB, where such a fold would change where a wrapped sum points.
const WASM_OPT_FLAGS = [
  '-O3',
  '--low-memory-unused',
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

function buildOne({ outName, profile, cargoFlags }, versions) {
  const cargoWasm = join(targetDir, 'wasm32-unknown-unknown', profile, 'lipsurf_wasm.wasm');
  const args = ['build', '--profile', profile, '--target', 'wasm32-unknown-unknown', '-p', 'lipsurf-wasm', ...cargoFlags];
  console.log(`build-wasm: cargo ${args.join(' ')}`);
  run('cargo', args);

  const out = wasmPath(outName);
  const glue = join(outDir, `${outName}.js`);
  const stampFile = join(outDir, `.build-stamp-${outName}`);
  const stamp = createHash('sha256')
    .update(readFileSync(cargoWasm))
    .update(versions)
    .update(WASM_OPT_FLAGS.join(' '))
    .digest('hex');
  const upToDate = existsSync(out) && existsSync(glue) && existsSync(stampFile) && readFileSync(stampFile, 'utf8') === stamp;
  if (upToDate) {
    console.log(`build-wasm: web/pkg/${outName} is up to date (same cargo output, tools and flags)`);
  } else {
    mkdirSync(outDir, { recursive: true });
    for (const f of [`${outName}.js`, `${outName}.d.ts`, `${outName}_bg.wasm`, `${outName}_bg.wasm.d.ts`, `.build-stamp-${outName}`]) {
      rmSync(join(outDir, f), { force: true });
    }
    console.log(`build-wasm: wasm-bindgen --target web → web/pkg/${outName}`);
    run('wasm-bindgen', ['--target', 'web', '--out-dir', outDir, '--out-name', outName, cargoWasm]);
    const before = wasmSizes(out).rawBytes;
    console.log(`build-wasm: wasm-opt ${WASM_OPT_FLAGS.join(' ')}`);
    run(process.execPath, [wasmOpt, ...WASM_OPT_FLAGS, out, '-o', out]);
    console.log(`build-wasm: wasm-opt ${formatKiB(before)} → ${formatKiB(wasmSizes(out).rawBytes)}`);
    writeFileSync(stampFile, stamp);
  }
  const { rawBytes, gzipBytes } = wasmSizes(out);
  const sizes = `${rawBytes} bytes (${formatKiB(rawBytes)}), gzip ${gzipBytes} bytes (${formatKiB(gzipBytes)})`;
  console.log(`build-wasm: web/pkg/${outName}_bg.wasm ${sizes}`);
}

function main() {
  withCargoBinOnPath();
  if (probeFails('wasm-bindgen')) {
    throw new Error('wasm-bindgen is not installed: run `node scripts/setup.mjs` first');
  }
  if (!existsSync(wasmOpt)) {
    throw new Error('node_modules/binaryen is missing: run `node scripts/setup.mjs` (or `npm install`) first');
  }
  // The stamp of the single build before there were two.
  rmSync(join(outDir, '.build-stamp'), { force: true });
  const versions = output('wasm-bindgen', ['--version']) + output(process.execPath, [wasmOpt, '--version']);
  for (const build of BUILDS) buildOne(build, versions);
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  try {
    main();
  } catch (e) {
    console.error(`build-wasm: FAILED: ${e instanceof Error ? e.message : e}`);
    process.exit(1);
  }
}
