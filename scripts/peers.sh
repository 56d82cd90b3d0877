#!/usr/bin/env bash
# Peers in one command (issue 9): scipy (Debian's python3-scipy) and geomstats (pinned in
# scripts/peers-requirements.txt, installed into .venv/) on the paper's 3R case and a seeded
# batch of random pairs, the workbench (build/geodesic) beside them in the same run; writes
# results/PEERS.md and results/peers.json. Installs only what is missing:
#  - .venv/ (and the workbench's build) through scripts/setup.sh when .venv/ is absent;
#  - Debian's python3-scipy (apt-get, as root or through sudo) when it is not installed;
#  - the packages of scripts/peers-requirements.txt into .venv/ when they are not there (a
#    stamp holds the file's hash; setup.sh rebuilding .venv/ removes it).
# It does not build the workbench otherwise: build/geodesic must exist (bash scripts/setup.sh).
# Arguments are passed to scripts/peers.py (--batch N, --seed S, --repeat K).
set -euo pipefail
cd "$(dirname "$0")/.."

[ -x .venv/bin/python ] || bash scripts/setup.sh

if ! dpkg-query -W -f='${Status}' python3-scipy 2>/dev/null | grep -q "install ok installed"; then
  echo "peers: installing python3-scipy"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends python3-scipy
fi

stamp=.venv/peers-requirements.sha256
want=$(sha256sum scripts/peers-requirements.txt | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ] || ! .venv/bin/python -c "import geomstats" 2>/dev/null; then
  echo "peers: installing scripts/peers-requirements.txt into .venv/"
  .venv/bin/pip install --quiet --disable-pip-version-check -r scripts/peers-requirements.txt
  echo "$want" > "$stamp"
fi

# Debian's interpreter runs the scipy peers, the workbench and the tables; .venv's the geomstats
# peer (scripts/peers_geomstats.py, called by peers.py).
exec /usr/bin/python3 scripts/peers.py "$@"
