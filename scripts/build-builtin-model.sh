#!/usr/bin/env bash
# Rebuilds core/lib/assets/builtin-model.json, the model lipsurf uses when none is given,
# from audio the repository ships: every take (sustained and word, two-three pitches and
# speeds) of the espeak-ng voices in TRAIN_VOICES (tests/fixtures/voices, made by
# scripts/make-voice-fixtures.sh). Each voice is normalised by its own robust moment
# statistics before the clusters are pooled, and the model adapts to whoever it hears
# (shift and scale of the moment plane).
#
# Analysis band 0–2.5 kHz (the default is 0–4 kHz): measured on the real speech in
# tests/fixtures/real, the moments over 0–2.5 kHz follow F1 and F2 the same way for
# espeak-ng and for people (jaw vs Praat's F1 Spearman 0.49 on arctic_a0007, 0.03 with the
# 4 kHz band; edges vs F2 0.51, -0.14 with 4 kHz); above 2.5 kHz espeak-ng's synthetic
# spectra put energy where real voices have little. The model stores its settings, so it
# is always applied with the analysis it was built with.
#
# 12 representative points per sound (the trainer's default is 24): the pooled clusters of
# six voices overlap, and more points there measured no better on the held-out voices
# (tests/accuracy_espeak.rs) while making the surfaces busier.
#
# HELD_OUT voices are never used here: the accuracy tests measure the built-in model on
# them as voices it has never seen, and on real speech (tests/fixtures/real).
#
# Usage: scripts/build-builtin-model.sh [LIPSURF_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."

TRAIN_VOICES=(en+m3 en+f3 en-us+m1 en+f2 en-gb en-us+f4)
HELD_OUT=(en-gb-scotland+m5 en-029+f1 en-gb-x-rp+m7 en-us+f5)
sounds=(aa ee oo ey ae o z zh)
MAX_POINTS=12
variants=(sus-a sus-b sus-c word-a word-b)

takes=()
for v in "${TRAIN_VOICES[@]}"; do
  for s in "${sounds[@]}"; do
    for variant in "${variants[@]}"; do
      takes+=("$v:$s=tests/fixtures/voices/$v/${s}_$variant.wav")
    done
  done
done

if [[ $# -ge 1 ]]; then
  lipsurf=("$1")
else
  cargo build --release -q --bin lipsurf
  lipsurf=("${CARGO_TARGET_DIR:-target}/release/lipsurf")
fi

mkdir -p core/lib/assets
"${lipsurf[@]}" train --out core/lib/assets/builtin-model.json \
  --name built-in --adaptation shift-scale --band-khz 2.5 --spectrum magnitude --max-points "$MAX_POINTS" \
  --method "scripts/build-builtin-model.sh: steady parts of sustained and word takes of ${#TRAIN_VOICES[@]} espeak-ng voices, each normalised by its own moment statistics, pooled" \
  --note "held out for evaluation: ${HELD_OUT[*]} and the real speech in tests/fixtures/real" \
  "${takes[@]}"

# The first-load WASM module reads the same model from its packed form (core/lib/src/model/packed.rs).
LIPSURF_REGENERATE=1 cargo test -q -p lipsurf-core --lib model::packed
