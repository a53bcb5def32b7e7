#!/usr/bin/env bash
# Beside experiments/scenarios.sh (camera at every controller step): the same controllers
# open loop (--sensing none: alpha held at 0), so that following is seen to come from
# steering, and with a 5-Hz camera (a frame every fourth 20-Hz controller step, acted on
# one camera period later), as a Raspberry Pi camera can be.
#   bash experiments/scenario_baselines.sh   (about 5 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
out=experiments/results/scenarios/baselines
mkdir -p "$out"
next() { case $1 in spider9) echo gecko7;; gecko7) echo babyA;; babyA) echo spider9;; esac; }
for r in spider9 gecko7 babyA; do
  w=$r  # the shipped learned controller of robot $r
  f=$(next "$r")
  fw=$f
  for mode in open camera5; do
    case $mode in open) sense=(--sensing none);; camera5) sense=(--sensing camera --camera-hz 5);; esac
    tol scenario fixed --robot "$r" --weights "$w" --target all --reps 5 "${sense[@]}" \
      --plot "$out/${r}_fixed_$mode.png" --json > "$out/${r}_fixed_$mode.json"
    tol scenario moving --robot "$r" --weights "$w" --reps 5 "${sense[@]}" \
      --plot "$out/${r}_moving_$mode.png" --json > "$out/${r}_moving_$mode.json"
    tol scenario double --robot "$r" --weights "$w" --follower "$f" --follower-weights "$fw" \
      --reps 5 "${sense[@]}" --plot "$out/${r}_double_$mode.png" --json \
      > "$out/${r}_double_$mode.json"
  done
done
