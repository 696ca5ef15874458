#!/usr/bin/env bash
# The planner tables of docs/benchmarks.md, solved by `gsd plan` with each heuristic and by
# Fast Downward's astar(lmcut()), one after the other per task (Fast Downward: see
# scripts/fd-lib.sh).
#   scripts/planner-vs-fd.sh [--ipc] [BINARY]
# Tasks: the paper's compiled tasks (`gsd compile --bound lower|upper`) for some of the
# paper's problems against themselves (robot and human the same problem; the paper's human
# copies make most compiled tasks trivially unsolvable); with --ipc, problems of
# ../shared/ipc themselves (unit costs, where a heuristic has something to count).
# Columns: task, then per planner: cost, expansions, wall seconds.
set -euo pipefail
source "$(dirname "$0")/fd-lib.sh"
ipc=false
if [[ ${1:-} == --ipc ]]; then ipc=true; shift; fi
bin=${1:-target/release/gsd}
shared=$(cd "$(dirname "$0")/../../shared" 2>/dev/null && pwd) || { echo "../shared not found" >&2; exit 2; }
fd_setup
work=$FD_WORK
echo "| task | blind cost | blind exp | blind s | lmcut cost | lmcut exp | lmcut s | FD cost | FD exp | FD s | lmcut/FD time |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
# One row: label, domain, problem.
row() {
  local blind lmcut fd
  blind=$(gsd_plan_cells "$bin" "$2" "$3" blind)
  lmcut=$(gsd_plan_cells "$bin" "$2" "$3" lmcut)
  fd=$(fd_cells "$2" "$3")
  # The last cell of each is its seconds.
  echo "| $1 | $blind | $lmcut | $fd | $(python3 -c "print(f'{${lmcut##*| }/${fd##*| }:.2f}')") |"
}
if $ipc; then
  for task in blocksworld:probBLOCKS-5-0 blocksworld:probBLOCKS-6-0 blocksworld:probBLOCKS-7-0 \
    blocksworld:probBLOCKS-7-1 depot:p01 depot:p02 depot:p03 elevator:s1-0 elevator:s2-0 \
    logistics:probLOGISTICS-4-0 logistics:probLOGISTICS-5-0 logistics:probLOGISTICS-6-0 \
    zenotravel:p01 zenotravel:p03 zenotravel:p05 zenotravel:p06; do
    IFS=: read -r dom p <<<"$task"
    row "$dom $p" "$shared/ipc/$dom/domain.pddl" "$shared/ipc/$dom/$p.pddl"
  done
else
  for spec in Blocksworld:1 Blocksworld:2 Depot:1 Depot:2 Elevator:3 Zenotravel:1 Zenotravel:3 Logistics:1; do
    IFS=: read -r dom i <<<"$spec"
    d=$shared/paper-benchmarks/$dom
    for bound in lower upper; do
      out=$work/$dom-$i-$bound
      "$bin" compile --robot-domain "$d/dom.pddl" --robot-problem "$d/prob$i.pddl" \
        --human-problem "$d/prob$i.pddl" --bound $bound -o "$out" >/dev/null
      row "$dom p$i $bound" "$out/domain.pddl" "$out/problem.pddl"
    done
  done
fi
rm -rf "$work"
