#!/usr/bin/env bash
# The hardening build (docs/hardening.md): clang, Debug at -O1 with AddressSanitizer and
# UndefinedBehaviorSanitizer (-fno-sanitize-recover: any report fails the test), geo_core also
# instrumented for libFuzzer so that scripts/fuzz.sh reuses this build, in build-asan/; then every
# test through ctest but the ones that count heap allocations (the counting global allocator of
# tests/allocation_counter.h replaces malloc, which ASan must own).
#   bash scripts/sanitize.sh [--build-only] [ctest arguments...]
# Installs clang-14 and its sanitizer runtimes if missing (after scripts/setup.sh has installed
# the rest: .venv/ must exist).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/hardening_env.sh

build_only=0
if [ "${1:-}" = "--build-only" ]; then
  build_only=1
  shift
fi

geo_hardening_configure
start=$SECONDS
cmake --build build-asan -j"$(nproc)" --target geodesic geo_tests geo_conformance_tests \
  geo_cli_tests fuzz_config fuzz_report
echo "sanitize: built in $((SECONDS - start)) s"
((build_only)) && exit 0

# Not here: geo_alloc_tests (not built: it counts allocations with a replacement of malloc, which
# ASan must own) and, in geo_conformance_tests, the allocation property and its control, which
# skip (GEO_NO_ALLOCATION_COUNTER, tests/CMakeLists.txt).
# The slowest end-to-end tests, if ever too slow under the sanitizers for CI's budget
# (docs/hardening.md): a ctest regex in GEO_SANITIZE_SLOW.
exclude="${GEO_SANITIZE_SLOW:-}"
start=$SECONDS
# The consumer tests (label consumer) build another project against the library with its own
# flags: packaging, not memory, and a second full compile.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" ${exclude:+-E "$exclude"} -LE consumer "$@"
echo "sanitize: tests ran in $((SECONDS - start)) s"
