#!/usr/bin/env bash
# Two gsd binaries' LM-cut against Fast Downward's astar(lmcut()), one after the other per
# task, 60 s each (docs/benchmarks.md, 2026-12-23). Fast Downward runs from the environment
# ../shared/tools/fd-check installs (run it once first).
#   scripts/lmcut-two-vs-fd.sh OLD NEW DOMAIN:PROBLEM...
# Prints one markdown row per task: per planner, cost, expansions and wall seconds.
set -euo pipefail
old=$1; new=$2; shift 2
venv=${GSD_FD_VENV:-$HOME/.cache/gsd-fd-venv}
driver=$(ls "$venv"/lib/python3*/site-packages/up_fast_downward/downward/fast-downward.py 2>/dev/null | head -n1)
[[ -n $driver ]] || { echo "Fast Downward not installed: run ../shared/tools/fd-check once" >&2; exit 2; }
work=$(mktemp -d)
seconds_since() { python3 -c "print(f'{$(date +%s.%N)-$1:.2f}')"; }
echo "| task | old cost | old exp | old s | new cost | new exp | new s | FD cost | FD exp | FD s |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for spec in "$@"; do
  IFS=: read -r d p <<<"$spec"
  row="| $(basename "$(dirname "$p")") $(basename "$p" .pddl)"
  for b in "$old" "$new"; do
    start=$(date +%s.%N)
    j=$(timeout 60 "$b" plan "$d" "$p" --heuristic lmcut --json 2>/dev/null || echo '{}')
    t=$(seconds_since "$start")
    read -r c e < <(python3 -c 'import json,sys; t=sys.stdin.read().strip(); d=json.loads(t or "{}"); print(d.get("cost","–"), d.get("expanded","–"))' <<<"$j")
    row="$row | $c | $e | $t"
  done
  start=$(date +%s.%N)
  fd=$(cd "$work" && timeout 60 "$venv/bin/python" "$driver" --plan-file "$work/plan" "$d" "$p" --search "astar(lmcut())" 2>&1 || true)
  t=$(seconds_since "$start")
  c=$( (grep -m1 -o 'Plan cost: [0-9]*' <<<"$fd" || true) | cut -d' ' -f3); c=${c:-–}
  e=$( (grep -o 'Expanded [0-9]* state' <<<"$fd" || true) | tail -1 | cut -d' ' -f2); e=${e:-–}
  echo "$row | $c | $e | $t |"
done
rm -rf "$work"
