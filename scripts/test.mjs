#!/usr/bin/env node
// `npm test`: every check, in order, stopping at the first failure. Each step has a banner;
// the last line is the plain "N passed, N failed" summary of the steps.
//
//   node scripts/test.mjs              all steps
//   node scripts/test.mjs --from NAME  start at step NAME (after setup), e.g. --from e2e

import { spawnSync } from 'node:child_process';
import { mkdtempSync, readdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, relative } from 'node:path';
import { fileURLToPath } from 'node:url';
import { setup, withCargoBinOnPath } from './setup.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const bin = (name) => join(root, 'node_modules', '.bin', name);
const REALMS = ['web/shared', 'web/ui', 'web/worker', 'web/worklet', 'tests'];

/** Files under `dir` whose names end with `suffix`. */
function findFiles(dir, suffix) {
  const found = [];
  for (const entry of readdirSync(dir)) {
    const path = join(dir, entry);
    if (statSync(path).isDirectory()) found.push(...findFiles(path, suffix));
    else if (entry.endsWith(suffix)) found.push(path);
  }
  return found.sort();
}

function sh(cmd, args, env = process.env) {
  const r = spawnSync(cmd, args, { cwd: root, stdio: 'inherit', env });
  if (r.error) throw r.error;
  if (r.status !== 0) throw new Error(`${cmd} ${args.join(' ')} exited with ${r.status ?? r.signal}`);
}

function unitTests() {
  const out = mkdtempSync(join(tmpdir(), 'lipsurf-unit-'));
  try {
    sh(bin('tsc'), ['-p', 'web/tsconfig.test.json', '--outDir', out]);
    writeFileSync(join(out, 'package.json'), '{ "type": "module" }\n');
    const files = findFiles(out, '.test.js');
    if (files.length === 0) throw new Error('no unit test files were compiled');
    console.log(`unit tests: ${files.map((f) => relative(out, f)).join(', ')}`);
    sh(process.execPath, ['--test', '--test-reporter=spec', ...files]);
  } finally {
    rmSync(out, { recursive: true, force: true });
  }
}

const STEPS = [
  { name: 'setup', run: () => setup({ browser: true }) },
  { name: 'fmt', title: 'cargo fmt --all --check', run: () => sh('cargo', ['fmt', '--all', '--check']) },
  {
    name: 'clippy',
    title: 'cargo clippy --workspace --all-targets -- -D warnings',
    run: () => sh('cargo', ['clippy', '--workspace', '--all-targets', '--', '-D', 'warnings']),
  },
  {
    name: 'fuzz-check',
    // The fuzz targets run on nightly (cargo fuzz), outside `npm test`; this keeps them
    // building against the library's current API on stable. Without libFuzzer's C++ (the
    // `link` feature) and in the workspace's target directory, so it adds little to the disk.
    title: 'cargo check --manifest-path fuzz/Cargo.toml --bins --no-default-features',
    run: () =>
      sh('cargo', [
        'check',
        '--manifest-path',
        'fuzz/Cargo.toml',
        '--bins',
        '--no-default-features',
        '--target-dir',
        join(root, 'target', 'fuzz-check'),
      ]),
  },
  {
    name: 'cargo-test',
    // The test profile (opt-level 2, no LTO): fat-LTO linking of every test binary would
    // cost more than the optimisation saves in test run time.
    title: 'cargo test --workspace',
    run: () => sh('cargo', ['test', '--workspace']),
  },
  {
    name: 'wasm',
    title: 'WASM build (scripts/build-wasm.mjs)',
    run: () => sh(process.execPath, ['scripts/build-wasm.mjs']),
  },
  {
    name: 'tsc',
    title: `tsc --noEmit per realm (${REALMS.join(', ')})`,
    run: () => {
      for (const realm of REALMS) {
        console.log(`tsc --noEmit -p ${realm}`);
        sh(bin('tsc'), ['--noEmit', '-p', realm]);
      }
    },
  },
  { name: 'unit', title: 'unit tests (node --test)', run: unitTests },
  { name: 'vite-build', title: 'vite build', run: () => sh(bin('vite'), ['build', '--logLevel', 'warn']) },
  {
    name: 'cli',
    title: 'cargo build --release -p lipsurf-cli',
    run: () => sh('cargo', ['build', '--release', '-p', 'lipsurf-cli']),
  },
  {
    name: 'e2e',
    title: 'Playwright end-to-end (headless Chromium)',
    run: () => sh(bin('playwright'), ['test', '--project', 'e2e']),
  },
];

function banner(text) {
  const line = '═'.repeat(Math.max(60, text.length + 4));
  console.log(`\n${line}\n  ${text}\n${line}`);
}

async function main() {
  withCargoBinOnPath();
  // A test run rebuilds little between runs worth caching: incremental data would add ~0.8 GB
  // to a clean clone's target/ and slow its first build.
  process.env.CARGO_INCREMENTAL ??= '0';
  const fromIndex = process.argv.indexOf('--from');
  const from = fromIndex >= 0 ? process.argv[fromIndex + 1] : undefined;
  if (from !== undefined && !STEPS.some((s) => s.name === from)) {
    console.error(`unknown step '${from}'; steps: ${STEPS.map((s) => s.name).join(', ')}`);
    process.exit(2);
  }
  let started = from === undefined;
  const results = [];
  for (const [i, step] of STEPS.entries()) {
    if (!started && step.name !== 'setup' && step.name !== from) continue;
    if (step.name === from) started = true;
    banner(`[${i + 1}/${STEPS.length}] ${step.title ?? step.name}`);
    const t0 = performance.now();
    try {
      await step.run();
      const s = ((performance.now() - t0) / 1000).toFixed(1);
      results.push({ step, ok: true, s });
      console.log(`✔ ${step.name} (${s} s)`);
    } catch (e) {
      const s = ((performance.now() - t0) / 1000).toFixed(1);
      results.push({ step, ok: false, s });
      banner(`✖ FAILED at step ${step.name}: ${e instanceof Error ? e.message : e}`);
      break;
    }
  }
  const passed = results.filter((r) => r.ok).length;
  const failed = results.length - passed;
  const skipped = STEPS.length - results.length;
  console.log('\nsteps: ' + results.map((r) => `${r.ok ? '✔' : '✖'} ${r.step.name} ${r.s}s`).join('  '));
  console.log(`${passed} passed, ${failed} failed${skipped > 0 ? `, ${skipped} skipped` : ''}`);
  process.exit(failed > 0 ? 1 : 0);
}

main();
