#!/usr/bin/env bash
# Grounding against Fast Downward's translator, folder by folder of ../shared/ipc-all, one after
# the other: `gsd check` (parse and ground both models; the same problem on both sides) and
# `fast-downward.py --translate` (parse, ground, invariants, finite-domain output), wall seconds.
#   scripts/translate-vs-check.sh [--timeout SECONDS] [--skip N] [BINARY]
# (`--skip N` leaves out the first N folders, to continue a run).
# Fast Downward runs from the environment ../shared/tools/fd-check installs (run it once).
set -euo pipefail
limit=60
skip=0
while [[ ${1:-} == --* ]]; do
  case $1 in
    --timeout) limit=$2; shift 2 ;;
    --skip) skip=$2; shift 2 ;;
    *) echo "unknown flag $1" >&2; exit 2 ;;
  esac
done
bin=${1:-target/release/gsd}
all=$(cd "$(dirname "$0")/../../shared/ipc-all" 2>/dev/null && pwd) || { echo "../shared/ipc-all not found" >&2; exit 2; }
venv=${GSD_FD_VENV:-$HOME/.cache/gsd-fd-venv}
driver=$(ls "$venv"/lib/python3*/site-packages/up_fast_downward/downward/fast-downward.py 2>/dev/null | head -n1)
[[ -n $driver ]] || { echo "Fast Downward not installed: run ../shared/tools/fd-check once" >&2; exit 2; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
now() { python3 -c 'import time; print(time.monotonic())'; }
echo "| folder | gsd check s | exit | FD translate s | exit | ratio |"
echo "|---|---:|---:|---:|---:|---:|"
n=0
for dir in "$all"/*/; do
  n=$((n + 1))
  [[ $n -le $skip ]] && continue
  name=$(basename "$dir")
  prob=$(ls "$dir" | grep -v -e '^domain.pddl$' -e README | head -1)
  t0=$(now)
  set +e
  timeout "$limit" "$bin" check --robot-domain "$dir/domain.pddl" --robot-problem "$dir/$prob" \
    --human-problem "$dir/$prob" >/dev/null 2>&1
  gc=$?
  t1=$(now)
  (cd "$work" && timeout "$limit" "$venv/bin/python" "$driver" --translate "$dir/domain.pddl" "$dir/$prob" >/dev/null 2>&1)
  fc=$?
  t2=$(now)
  set -e
  python3 -c "
g=$t1-$t0; f=$t2-$t1
print(f'| $name | {g:.2f} | $gc | {f:.2f} | $fc | {g/f:.2f} |')"
done
