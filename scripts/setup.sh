#!/usr/bin/env bash
# Installs what the workbench needs and is missing, then configures and builds it in Release into
# build/. Safe to run again: it does only what is left to do.
#  - Debian packages (apt-get, as root or through sudo): compilers, Eigen, SUNDIALS, Ipopt, ...;
#  - .venv/: a Python virtual environment with the pinned packages of requirements.txt, among
#    them Pinocchio's C++ library and example-robot-data (PyPI wheels; not in Debian 12). It is
#    rebuilt when requirements.txt changes.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make pkg-config git libeigen3-dev libsundials-dev coinor-libipopt-dev
          nlohmann-json3-dev libbenchmark-dev libgtest-dev libcli11-dev python3 python3-venv
          python3-pip python3-matplotlib python3-numpy python3-pytest pybind11-dev libopenmpi-dev
          openmpi-bin)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Debian's interpreter, so that the venv does not depend on whichever python3 is first on PATH.
python=/usr/bin/python3
stamp=.venv/requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: creating .venv/ with the packages of requirements.txt"
  rm -rf .venv
  "$python" -m venv .venv
  .venv/bin/pip install --quiet --disable-pip-version-check -r requirements.txt
  echo "$want" > "$stamp"
fi
prefix=$(.venv/bin/python -m cmeel cmake 2>/dev/null)

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix"
cmake --build build -j"$(nproc)"
