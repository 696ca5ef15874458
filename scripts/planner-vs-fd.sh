#!/usr/bin/env bash
# The planner tables of docs/benchmarks.md, solved by `gsd plan` with each heuristic and by
# Fast Downward's astar(lmcut()), one after the other per task. Fast Downward runs from the
# environment ../shared/tools/fd-check installs (run it once first), called directly so that
# its log gives the expansions.
#   scripts/planner-vs-fd.sh [--ipc] [BINARY]
# Tasks: the paper's compiled tasks (`gsd compile --bound lower|upper`) for some of the
# paper's problems against themselves (robot and human the same problem; the paper's human
# copies make most compiled tasks trivially unsolvable); with --ipc, problems of
# ../shared/ipc themselves (unit costs, where a heuristic has something to count).
# Columns: task, then per planner: cost, expansions, wall seconds.
set -euo pipefail
ipc=false
if [[ ${1:-} == --ipc ]]; then ipc=true; shift; fi
bin=${1:-target/release/gsd}
shared=$(cd "$(dirname "$0")/../../shared" 2>/dev/null && pwd) || { echo "../shared not found" >&2; exit 2; }
work=$(mktemp -d)
venv=${GSD_FD_VENV:-$HOME/.cache/gsd-fd-venv}
driver=$(ls "$venv"/lib/python3*/site-packages/up_fast_downward/downward/fast-downward.py 2>/dev/null | head -n1)
[[ -n $driver ]] || { echo "Fast Downward not installed: run ../shared/tools/fd-check once" >&2; exit 2; }
echo "| task | blind cost | blind exp | blind s | lmcut cost | lmcut exp | lmcut s | FD cost | FD exp | FD s | lmcut/FD time |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
# One row: label, domain, problem.
row() {
  local row c e t lt fd ratio j start
  row="| $1"
  for h in blind lmcut; do
    start=$(date +%s.%N)
    j=$(timeout 60 "$bin" plan "$2" "$3" --heuristic $h --json 2>/dev/null || echo '{}')
    t=$(python3 -c "print(f'{$(date +%s.%N)-$start:.2f}')")
    read -r c e < <(python3 -c 'import json,sys; t=sys.stdin.read().strip(); d=json.loads(t or "{}"); print(d.get("cost","–"), d.get("expanded","–"))' <<<"$j")
    row="$row | $c | $e | $t"
    if [[ $h == lmcut ]]; then lt=$t; fi
  done
  start=$(date +%s.%N)
  fd=$(cd "$work" && timeout 60 "$venv/bin/python" "$driver" --plan-file "$work/plan" \
    "$2" "$3" --search "astar(lmcut())" 2>&1 || true)
  t=$(python3 -c "print(f'{$(date +%s.%N)-$start:.2f}')")
  c=$( (grep -m1 -o 'Plan cost: [0-9]*' <<<"$fd" || true) | cut -d' ' -f3)
  grep -q 'provably unsolvable\|Completely explored' <<<"$fd" && c=none
  c=${c:-–}
  e=$( (grep -o 'Expanded [0-9]* state' <<<"$fd" || true) | tail -1 | cut -d' ' -f2); e=${e:-–}
  ratio=$(python3 -c "print(f'{$lt/$t:.2f}')")
  echo "$row | $c | $e | $t | $ratio |"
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
