#!/usr/bin/env bash
# Set up, then run the benchmarks (Release build) and keep their JSON in results/bench.json,
# their tables in results/BENCHMARKS.md and the chain-scaling plot in
# results/figures/bench/chain_scaling_rhs.png.
# Repetitions give medians; 0.2 s per repetition keeps the whole run (bench/bench_geodesic.cc's
# matrix and bench/bench_multibody.cc's multibody benchmarks) within about three minutes. Extra
# Google Benchmark flags given as arguments come last and win, e.g.
# --benchmark_filter='^paper/' or --benchmark_min_time=0.01 for a quick pass.
# GEO_BUILD_DIR (default build/) names the build directory: build/ is set up and built by
# scripts/setup.sh; another directory is configured (Release) and only its geo_bench is built.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${GEO_BUILD_DIR:-build}
if [ "$build_dir" = build ]; then
  bash scripts/setup.sh
else
  prefix=$(.venv/bin/python -m cmeel cmake 2>/dev/null)
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
  cmake --build "$build_dir" -j"$(nproc)" --target geo_bench
fi
mkdir -p results/figures/bench
# Random interleaving spreads each benchmark's repetitions over the whole run, so that a burst of
# load from elsewhere on the machine spoils one repetition of many benchmarks (which the median
# discards) rather than all of one.
"$build_dir"/geo_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_min_time=0.2 --benchmark_enable_random_interleaving=true \
  --benchmark_out=results/bench.json --benchmark_out_format=json "$@"
# Also replaces the NaN Google Benchmark writes for some counters, so bench.json stays JSON.
python3 scripts/bench_table.py results/bench.json results/BENCHMARKS.md
if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  /usr/bin/python3 scripts/bench_scaling.py results/bench.json results/figures/bench/chain_scaling_rhs.png \
    || echo "bench.sh: no chain-scaling figure (no chain_scaling benchmarks in this run?)"
else
  echo "bench.sh: /usr/bin/python3 has no matplotlib (python3-matplotlib): no figure"
fi
echo "wrote results/bench.json and results/BENCHMARKS.md"
