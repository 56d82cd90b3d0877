#!/usr/bin/env bash
# Set up, then run the benchmarks (Release build) and keep their JSON in results/bench.json.
# Repetitions give medians; 0.2 s per repetition keeps the whole matrix (bench/bench_geodesic.cc)
# within a few minutes. Extra Google Benchmark flags given as arguments come last and win, e.g.
# --benchmark_filter='^paper/' or --benchmark_min_time=0.01 for a quick pass.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p results
build/geo_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_min_time=0.2 \
  --benchmark_out=results/bench.json --benchmark_out_format=json "$@"
python3 scripts/bench_table.py results/bench.json results/BENCHMARKS.md
echo "wrote results/bench.json and results/BENCHMARKS.md"
