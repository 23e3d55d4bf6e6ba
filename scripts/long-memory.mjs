#!/usr/bin/env node
// Peak memory of `lipsurf analyze` on long inputs (issue 8: a 1-hour file analyses with
// memory beyond the input bounded). Writes 10-minute and 1-hour 48 kHz 16-bit WAV files of
// real speech (the ARCTIC clip with a pause, repeated) to the temporary directory, analyses
// each with the release CLI under /usr/bin/time -v, and prints the peak resident set size:
// streamed in blocks (files longer than --whole-max-s, 0 here), and for comparison read and
// analysed whole. Not part of `npm test` (about a minute of CPU); run it by hand:
//
//   node scripts/long-memory.mjs            (needs the release CLI: cargo build --release -p lipsurf-cli)

import { spawnSync } from 'node:child_process';
import { closeSync, existsSync, openSync, readFileSync, rmSync, writeSync } from 'node:fs';
import { loadavg, tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { wavHeader } from './wav-header.mjs';

const root = fileURLToPath(new URL('..', import.meta.url));
const targetDir = process.env.CARGO_TARGET_DIR ?? join(root, 'target');
const cli = join(targetDir, 'release', 'lipsurf');
const RATE_HZ = 48_000;

if (!existsSync(cli)) throw new Error(`${cli} is missing: cargo build --release -p lipsurf-cli`);

/** 16-bit mono samples of the clip at 48 kHz with 0.4 s of silence after it (sox resamples). */
function clipAt48k() {
  const out = join(tmpdir(), 'lipsurf-long-clip.wav');
  const r = spawnSync('sox', [join(root, 'tests/fixtures/real/arctic_a0007.wav'), '-r', String(RATE_HZ), '-b', '16', out, 'pad', '0', '0.4']);
  if (r.status !== 0) throw new Error(`sox failed: ${r.stderr}`);
  const b = readFileSync(out);
  rmSync(out);
  const at = b.indexOf('data', 12, 'latin1');
  return b.subarray(at + 8, at + 8 + b.readUInt32LE(at + 4));
}

/** A canonical WAV file of `seconds` of the clip repeated, written block by block. */
function writeLong(path, seconds, pcm) {
  const bytes = seconds * RATE_HZ * 2;
  const header = wavHeader(RATE_HZ, bytes);
  const fd = openSync(path, 'w');
  writeSync(fd, header);
  for (let left = bytes; left > 0; left -= Math.min(left, pcm.length)) writeSync(fd, pcm, 0, Math.min(left, pcm.length));
  closeSync(fd);
}

function peakKb(wav, wholeMaxS) {
  const out = join(tmpdir(), 'lipsurf-long-out.csv');
  const r = spawnSync('/usr/bin/time', ['-v', cli, 'analyze', wav, '--format', 'csv', '--out', out, '--whole-max-s', String(wholeMaxS)], { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`lipsurf analyze failed: ${r.stderr}`);
  rmSync(out, { force: true });
  const field = (name) => Number(new RegExp(`${name}: ([0-9.]+)`).exec(r.stderr)?.[1]);
  return { kb: field('Maximum resident set size \\(kbytes\\)'), userS: field('User time \\(seconds\\)') };
}

const pcm = clipAt48k();
for (const [label, seconds] of [['10 min', 600], ['1 h', 3600]]) {
  const wav = join(tmpdir(), `lipsurf-long-${seconds}s-48k.wav`);
  writeLong(wav, seconds, pcm);
  const streamed = peakKb(wav, 0);
  const whole = peakKb(wav, 1e9);
  rmSync(wav);
  const inputMb = (seconds * RATE_HZ * 4) / 1e6;
  console.log(
    `FIGURE long input ${label} at 48 kHz (f32 input ${inputMb.toFixed(0)} MB): peak RSS streamed ${streamed.kb} KB ` +
      `(user ${streamed.userS} s), read whole ${whole.kb} KB (user ${whole.userS} s); load average ` +
      loadavg().map((v) => v.toFixed(2)).join(' '),
  );
}
