#!/usr/bin/env bash
# The main job: set up, then run every shipped experiment into results/, tabulate them and draw
# the figures.
#  - paper_3r:            the paper's line by RK4 shooting, CVODE shooting and Ipopt collocation,
#                         each against the closed form (reachable reading d = h = 0, Finding 1);
#  - paper_3r_elbow_down: the same line on the other IK branch;
#  - paper_3r_settings:   finite-difference vs variational Jacobian, coarse vs fine RK4;
#  - paper_3r_metrics:    arc length vs kinetic energy vs the baseline planners;
#  - paper_3r_baselines:  the baselines against RK4 shooting alone;
#  - paper_wheels:        eq 16 as printed vs the exact wheel metric (Finding 2), and where a
#                         real differential drive goes (Finding 3);
#  - paper_3r_sweep:      the accuracy/cost frontier of every solver on the paper case;
#  - long_motion_3r:      a long line that defeats single shooting; multiple shooting and
#                         collocation solve it;
#  - puma560_metrics:     PUMA 560: pose vs arc length vs kinetic energy vs the baselines, the
#                         pose geodesic against its closed form (the pose line);
#  - panda_ke:            Panda (URDF): the kinetic-energy geodesic by four solvers;
#  - chain_scaling_n*:    the generated n-link chain, n = 3 ... 100: the cost of a solve vs n;
#  - mobile_3r_whole_body: the paper's mobile manipulator as one body: the paper's split plan
#                         driven by a real drive, a sliding base, penalty metrics, and the
#                         no-slip geodesic by shooting and collocation;
#  - mobile_penalty_continuation: the penalty metric's geodesics as its weight grows
#                         (scripts/penalty_continuation.py), towards the no-slip plan;
#  - paper_3r_batch:      10,000 random pairs of the paper arm by `geodesic batch`: which have
#                         a smooth geodesic (the closed form), and auto against it;
#  - puma560_ke_batch, panda_ke_batch: 1,000 random pairs each, kinetic energy, auto;
#                         results/<name>.jsonl (not committed), results/BATCH.md and figures;
#  - paper_3r_as_written: the refusal of the endpoints as printed (d = h = 1);
#  - REPORT.md:           `geodesic report` of every result; figures/: scripts/plot.py.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p results/figures
rm -f results/figures/*.png

# Experiments in which some runs are expected not to converge (exit status 3): the sweep's
# coarsest settings are flagged inaccurate, single shooting fails on the long motion, and the
# paper's split plan, driven by a real drive, misses the whole-body goal (misses_goal).
expect_partial=" paper_3r_sweep long_motion_3r mobile_3r_whole_body "
results=()
chains=$(cd experiments/configs && ls chain_scaling_n*.json | sed 's/\.json$//')
for name in paper_3r paper_3r_elbow_down paper_3r_settings paper_3r_metrics paper_3r_baselines \
  paper_wheels paper_3r_sweep long_motion_3r puma560_metrics panda_ke $chains \
  mobile_3r_whole_body; do
  set +e
  build/geodesic run "experiments/configs/$name.json" --out "results/$name.json"
  status=$?
  set -e
  if [ "$status" -ne 0 ] && ! { [ "$status" -eq 3 ] && [[ "$expect_partial" == *" $name "* ]]; }; then
    echo "reproduce: $name ended with exit status $status" >&2
    exit 1
  fi
  results+=("results/$name.json")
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

# The batches: every pair, every core; the summaries into results/BATCH.md. The JSON Lines files
# are large and stay out of git (.gitignore); their summaries and figures are committed.
batches=()
for name in paper_3r_batch puma560_ke_batch panda_ke_batch; do
  rm -f "results/$name.jsonl"
  build/geodesic batch "experiments/configs/$name.json" --out "results/$name.jsonl"
  batches+=("results/$name.jsonl")
  /usr/bin/python3 scripts/plot_batch.py "results/$name.jsonl" --out-dir results/figures
done
build/geodesic report "${batches[@]}" --out results/BATCH.md
echo "wrote results/BATCH.md"

# The penalty metric continued in its weight (shooting from the joint line stalls beyond w ≈ 10).
/usr/bin/python3 scripts/penalty_continuation.py --w-max 1000
build/geodesic report "${results[@]}" --out results/REPORT.md
echo "wrote results/REPORT.md"
/usr/bin/python3 scripts/plot.py "${results[@]}" --out results/figures
