# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: the sanitizer build's toolchain and runtime
# options (docs/hardening.md).

# Sanitizer reports fail the program; LeakSanitizer ignores only the third-party leaks named in
# fuzz/lsan.supp.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"

# clang-14, its sanitizer runtimes and libFuzzer (Debian 12), installed when missing.
geo_hardening_packages() {
  local missing=() p
  for p in clang-14 libclang-rt-14-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "hardening: installing ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
}

# Configures build-asan/: Debug at -O1 (Eigen at -O0 is very slow; the tests at -O0,
# tests/CMakeLists.txt), line tables only for the reports' file:line (full -g compiles slower),
# ASan + UBSan on every target, geo_core instrumented for libFuzzer and the fuzz targets
# (GEO_SANITIZE, GEO_FUZZ in CMakeLists.txt); ccache when installed; the cmeel prefix of .venv/
# as scripts/setup.sh.
geo_hardening_configure() {
  geo_hardening_packages
  if [ ! -x .venv/bin/python ]; then
    echo "hardening: .venv/ is missing: run bash scripts/setup.sh first" >&2
    exit 1
  fi
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  local start=$SECONDS
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" -DGEO_SANITIZE=ON -DGEO_FUZZ=ON \
    -DGEO_BUILD_BENCHMARKS=OFF \
    -DGEO_BUILD_PYTHON=OFF \
    -DCMAKE_PREFIX_PATH="$(.venv/bin/python -m cmeel cmake)" "${launcher[@]}" >/dev/null
  echo "hardening: configured build-asan/ in $((SECONDS - start)) s"
}
