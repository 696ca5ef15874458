#!/usr/bin/env bash
# Two gsd binaries' LM-cut against Fast Downward's astar(lmcut()), one after the other per
# task, 60 s each (docs/benchmarks.md, 2026-12-23). Fast Downward: see scripts/fd-lib.sh.
#   scripts/lmcut-two-vs-fd.sh OLD NEW DOMAIN:PROBLEM...
# Prints one markdown row per task: per planner, cost, expansions and wall seconds.
set -euo pipefail
source "$(dirname "$0")/fd-lib.sh"
old=$1; new=$2; shift 2
fd_setup
echo "| task | old cost | old exp | old s | new cost | new exp | new s | FD cost | FD exp | FD s |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for spec in "$@"; do
  IFS=: read -r d p <<<"$spec"
  row="| $(basename "$(dirname "$p")") $(basename "$p" .pddl)"
  for b in "$old" "$new"; do
    row="$row | $(gsd_plan_cells "$b" "$d" "$p" lmcut)"
  done
  echo "$row | $(fd_cells "$d" "$p") |"
done
rm -rf "$FD_WORK"
