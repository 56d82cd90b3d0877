#!/usr/bin/env bash
# Fuzzes the config loader and `geodesic report`'s readers (docs/hardening.md) with libFuzzer,
# under ASan and UBSan, in the sanitizer build (build-asan/, scripts/sanitize.sh): both targets at
# once, each for N seconds (default 60), from the seed corpora (experiments/configs/*.json,
# fuzz/corpus/) and the kept regressions (fuzz/regressions/). Inputs it finds new coverage with
# go to build-asan/fuzz/corpus/; a failing input to build-asan/fuzz/artifacts/, and the script
# fails: keep it under fuzz/regressions/<target>/ with a fix and a test.
#   bash scripts/fuzz.sh [--seconds N]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/hardening_env.sh

seconds=60
while (($#)); do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    *) echo "usage: bash scripts/fuzz.sh [--seconds N]" >&2; exit 2 ;;
  esac
done

geo_hardening_configure
start=$SECONDS
cmake --build build-asan -j"$(nproc)" --target fuzz_config fuzz_report
echo "fuzz: built in $((SECONDS - start)) s"

# Every input at most 64 kB (the seeds are at most 16 kB), at most 10 s and 2 GB each.
declare -A seeds=([config]="experiments/configs fuzz/corpus/config"
                  [report]="fuzz/corpus/report")
pids=()
for kind in config report; do
  work=build-asan/fuzz/corpus/$kind
  artifacts=build-asan/fuzz/artifacts/$kind
  mkdir -p "$work" "$artifacts"
  mkdir -p fuzz/regressions/$kind
  # shellcheck disable=SC2086
  build-asan/fuzz/fuzz_$kind -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -dict=fuzz/json.dict -print_final_stats=1 -artifact_prefix="$artifacts/" \
    "$work" ${seeds[$kind]} fuzz/regressions/$kind > "build-asan/fuzz/$kind.log" 2>&1 &
  pids+=($!)
done
status=0
for i in 0 1; do
  kind=$([ $i -eq 0 ] && echo config || echo report)
  if wait "${pids[$i]}"; then
    echo "fuzz: fuzz_$kind: no failure in ${seconds} s ($(grep -o 'stat::number_of_executed_units: [0-9]*' "build-asan/fuzz/$kind.log" | cut -d' ' -f2) inputs)"
  else
    status=1
    echo "fuzz: fuzz_$kind FAILED; its log (build-asan/fuzz/$kind.log) ends:" >&2
    tail -n 60 "build-asan/fuzz/$kind.log" >&2
    echo "fuzz: the input is in build-asan/fuzz/artifacts/$kind/: keep it under fuzz/regressions/$kind/" >&2
  fi
done
exit $status
