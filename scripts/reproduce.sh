#!/usr/bin/env bash
# The main job: set up, then reproduce the paper's experiment into results/.
#  - results/paper_3r.json: the paper's end-effector line planned by RK4 shooting on the
#    reachable reading of its endpoints (d = h = 0; model.md Finding 1);
#  - results/paper_3r_elbow_down.json: the same line on the other IK branch;
#  - results/paper_3r_settings.json: the same line under three solver settings;
#  - results/paper_3r_as_written.txt: the refusal of the endpoints as printed (d = h = 1);
#  - results/SUMMARY.md: the runs side by side (scripts/summary.py).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p results

for name in paper_3r paper_3r_elbow_down paper_3r_settings; do
  build/geodesic run "experiments/configs/$name.json" --out "results/$name.json"
done

# As printed, the config must be refused (exit 2) with the out-of-reach message.
set +e
rm -f results/paper_3r_as_written.json
build/geodesic run experiments/configs/paper_3r_as_written.json \
  --out results/paper_3r_as_written.json 2> results/paper_3r_as_written.txt
status=$?
set -e
if [ "$status" -ne 2 ] || [ -e results/paper_3r_as_written.json ]; then
  echo "reproduce: paper_3r_as_written.json should be refused with exit 2, got $status" >&2
  exit 1
fi
echo "paper_3r_as_written refused as expected: $(cat results/paper_3r_as_written.txt)"

python3 scripts/summary.py results/paper_3r.json results/paper_3r_elbow_down.json \
  results/paper_3r_settings.json > results/SUMMARY.md
echo "wrote results/SUMMARY.md"
