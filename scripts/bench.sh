#!/usr/bin/env bash
# Set up, then run the benchmarks (Release build) and keep their JSON in results/bench.json.
# Repetitions give medians; pass extra Google Benchmark flags as arguments.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p results
build/geo_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out=results/bench.json --benchmark_out_format=json "$@"
python3 scripts/bench_table.py results/bench.json results/BENCHMARKS.md
echo "wrote results/bench.json and results/BENCHMARKS.md"
