#!/usr/bin/env bash
# The README's scenario figures: the three scenarios for the three seed robots, with the
# shipped learned controllers (tol/data/learned/) (camera sensing, 5 repetitions each).
#   bash experiments/scenarios.sh            (about 15 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
out=experiments/results/scenarios
mkdir -p "$out"
next() { case $1 in spider9) echo gecko7;; gecko7) echo babyA;; babyA) echo spider9;; esac; }
for r in spider9 gecko7 babyA; do
  w=$r  # the shipped learned controller of robot $r
  tol scenario fixed --robot "$r" --weights "$w" --target all --reps 5 --sensing camera \
    --plot "$out/${r}_fixed.png" --json > "$out/${r}_fixed.json"
  tol scenario moving --robot "$r" --weights "$w" --reps 5 --sensing camera \
    --plot "$out/${r}_moving.png" --json > "$out/${r}_moving.json"
  f=$(next "$r")
  tol scenario double --robot "$r" --weights "$w" --follower "$f" \
    --follower-weights "$f" --reps 5 --sensing camera \
    --plot "$out/${r}_double.png" --json > "$out/${r}_double.json"
done
