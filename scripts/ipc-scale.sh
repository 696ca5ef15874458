#!/usr/bin/env bash
# The IPC scale table of docs/benchmarks.md: every problem of ../shared/ipc, the same problem on
# both sides, `gsd bounds --json` with each binary given, run one after the other per problem.
#   scripts/ipc-scale.sh [--max-memory SIZE] [--timeout SECONDS] [--only REGEX] [--exhaustive] NAME=BINARY...
# (`--only` keeps the problems whose "domain problem" matches, e.g. 'depot p1|zenotravel';
# `--exhaustive` passes gsd's flag of that name: every reachable state stored).
# Prints one markdown row per problem and binary: exit code, states per model (stored, or
# reached when a limit stopped it), seconds, peak resident MB (GNU time), peak bytes per state.
set -euo pipefail
mem=1G
limit=120
only=.
extra=()
while [[ $# -gt 0 && $1 == --* ]]; do
  case $1 in
    --max-memory) mem=$2; shift 2 ;;
    --timeout) limit=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --exhaustive) extra+=(--exhaustive); shift ;;
    *) echo "unknown flag $1" >&2; exit 2 ;;
  esac
done
ipc=$(cd "$(dirname "$0")/../../shared/ipc" 2>/dev/null && pwd) || { echo "../shared/ipc not found" >&2; exit 2; }
echo "| problem | binary | exit | states | s | peak MB | bytes/state |"
echo "|---|---|---:|---:|---:|---:|---:|"
for dom in blocksworld depot elevator logistics zenotravel; do
  for p in $(ls "$ipc/$dom" | grep -v -e '^domain.pddl$' -e README | sort -V); do
    [[ "$dom ${p%.pddl}" =~ $only ]] || continue
    for nb in "$@"; do
      name=${nb%%=*}; bin=${nb#*=}
      out=$(mktemp); err=$(mktemp); tm=$(mktemp)
      set +e
      /usr/bin/time -f "%e %M" -o "$tm" timeout "$limit" "$bin" bounds --json --max-memory "$mem" \
        --robot-domain "$ipc/$dom/domain.pddl" --robot-problem "$ipc/$dom/$p" --human-problem "$ipc/$dom/$p" \
        "${extra[@]}" >"$out" 2>"$err"
      code=$?
      set -e
      read -r secs kb < <(tail -1 "$tm")
      if [[ $code == 0 ]]; then
        states=$(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(max(d["states"]["human"], d["states"]["robot"]))' "$out")
      else
        # "N states stored" in the limit's message, if it says.
        states=$(grep -o '[0-9,]* states stored' "$err" | head -1 | tr -d , | cut -d' ' -f1 || true)
        [[ $code == 124 ]] && states="(timeout)"
      fi
      bps="–"
      if [[ $states =~ ^[0-9]+$ && $states -gt 1000 ]]; then
        bps=$(python3 -c "print(f'{$kb*1024/$states:.1f}')")
      fi
      printf '| %s %s | %s | %s | %s | %s | %s | %s |\n' "$dom" "${p%.pddl}" "$name" "$code" "${states:-?}" "$secs" "$((kb / 1024))" "$bps"
      rm -f "$out" "$err" "$tm"
    done
  done
done
