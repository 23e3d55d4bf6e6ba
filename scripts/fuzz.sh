#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ for SECONDS each (default 60), one after the other,
# at low priority on one core, and prints libFuzzer's figures per target: executions, edge
# coverage (cov), features (ft) and corpus size. A crash stops nothing: its input is kept in
# fuzz/artifacts/TARGET/ and reported at the end (turn it into a test in
# core/lib/tests/fuzz_regressions.rs).
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#
# Needs the nightly toolchain and cargo-fuzz (`cargo +nightly install cargo-fuzz`). Seeds come
# from tests/fixtures/corpus/TARGET (scripts/make-fuzz-corpus.py writes them); what the fuzzer
# finds grows in $FUZZ_WORK/corpus/TARGET (default target-fuzz/ beside the repository's
# target dir), which is not committed. Each input must finish within 10 s.
set -u
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(wav analysis model_json model_points timeline_render)
fi
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$PWD/target-fuzz}
work=${FUZZ_WORK:-$CARGO_TARGET_DIR/work}
declare -A max_len=([wav]=16384 [analysis]=16384 [model_json]=65536 [model_points]=1024 [timeline_render]=16384)

# Build once (debug assertions on, so overflows count as crashes), then run the binaries
# themselves: `cargo fuzz run` would rebuild whenever a source file changes mid-run.
(cd fuzz && nice -n 10 cargo +nightly fuzz build -a) || exit 1
bin_dir=$CARGO_TARGET_DIR/x86_64-unknown-linux-gnu/release
summary=()
failed=0
for t in "${targets[@]}"; do
  corpus=$work/corpus/$t
  mkdir -p "$corpus" "fuzz/artifacts/$t"
  [ "$t" = model_json ] && cp core/lib/assets/builtin-model.json "$corpus/builtin-model.json"
  log=$work/$t.log
  echo "== $t: ${seconds} s"
  nice -n 10 "$bin_dir/$t" "$corpus" "tests/fixtures/corpus/$t" -artifact_prefix="fuzz/artifacts/$t/" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len="${max_len[$t]:-16384}" \
    -print_final_stats=1 >"$log" 2>&1
  rc=$?
  runs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | tail -1 | awk '{print $2}')
  stat=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(echo "$stat" | grep -o 'cov: [0-9]*' | awk '{print $2}')
  ft=$(echo "$stat" | grep -o 'ft: [0-9]*' | awk '{print $2}')
  corp=$(echo "$stat" | grep -o 'corp: [0-9]*' | awk '{print $2}')
  # A crash ends the run before libFuzzer's "Done" line: count to its last status line.
  runs=${runs:-$(echo "$stat" | grep -o '^#[0-9]*' | tr -d '#')}
  crash=$(grep -o 'Test unit written to .*' "$log" | sed 's/Test unit written to //')
  if [ $rc -ne 0 ]; then failed=1; fi
  summary+=("$(printf '%-16s %12s %8s %8s %8s  %s' "$t" "${runs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "${crash:-no crash}")")
done
echo
printf '%-16s %12s %8s %8s %8s  %s\n' target executions cov ft corpus outcome
printf '%s\n' "${summary[@]}"
echo "logs: $work/*.log"
exit $failed
