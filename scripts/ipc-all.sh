#!/usr/bin/env bash
# The IPC collection table of docs/benchmarks.md: for every folder of ../shared/ipc-all, the
# same problem on both sides, under default limits and a wall-clock limit per command:
#   scripts/ipc-all.sh [--timeout SECONDS] [--engine ENGINE] [--folders FILE] [BINARY]
# `--engine` is passed to `gsd bounds`; `--folders` names the folders to run, one per line
# (default: every folder).
# `read`: `gsd check` exit code (0 read, 2 refused with the reason's first line, 124 timeout)
# and its seconds (parsing and grounding both models).
# `bounds`: `gsd bounds --json` outcome (answered, limit: which, timeout), states per model
# (stored, or reached when a limit stopped it), seconds and peak resident MB (GNU time).
set -euo pipefail
limit=20
engine=()
folders=
while [[ ${1:-} == --* ]]; do
  case $1 in
    --timeout) limit=$2 ;;
    --engine) engine=(--engine "$2") ;;
    --folders) folders=$2 ;;
    *) echo "unknown flag $1" >&2; exit 2 ;;
  esac
  shift 2
done
bin=${1:-target/release/gsd}
all=$(cd "$(dirname "$0")/../../shared/ipc-all" 2>/dev/null && pwd) || { echo "../shared/ipc-all not found" >&2; exit 2; }
echo "| folder | read | check s | bounds | states | s | peak MB |"
echo "|---|---|---:|---|---:|---:|---:|"
for dir in "$all"/*/; do
  name=$(basename "$dir")
  if [[ -n $folders ]] && ! grep -qx "$name" "$folders"; then continue; fi
  prob=$(ls "$dir" | grep -v -e '^domain.pddl$' -e README | head -1)
  args=(--robot-domain "$dir/domain.pddl" --robot-problem "$dir/$prob" --human-problem "$dir/$prob")
  err=$(mktemp); out=$(mktemp); tm=$(mktemp)
  set +e
  /usr/bin/time -f "%e" -o "$tm" timeout "$limit" "$bin" check "${args[@]}" >/dev/null 2>"$err"
  code=$?
  set -e
  csecs=$(tail -1 "$tm")
  case $code in
    0) read=ok ;;
    124) read="timeout (${limit} s)" ;;
    *) read="refused: $(grep -m1 -o 'error[^:]*: .*' "$err" | cut -c1-90 | tr '|' '/')" ;;
  esac
  bounds="–"; states="–"; secs="–"; mb="–"
  if [[ $code == 0 ]]; then
    set +e
    /usr/bin/time -f "%e %M" -o "$tm" timeout "$limit" "$bin" bounds --json "${engine[@]}" "${args[@]}" >"$out" 2>"$err"
    code=$?
    set -e
    read -r secs kb < <(tail -1 "$tm")
    mb=$((kb / 1024))
    case $code in
      0) bounds=answered
         states=$(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(max(d["states"]["human"], d["states"]["robot"]))' "$out") ;;
      3) bounds="limit: $(grep -m1 -o '[a-z]* limit reached' "$err")"
         states=$(grep -o '[0-9,]* states stored' "$err" | head -1 | tr -d , | cut -d' ' -f1) ;;
      124) bounds="timeout (${limit} s)" ;;
      *) bounds="exit $code: $(head -c 80 "$err" | tr '\n|' ' /')" ;;
    esac
  fi
  printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$name" "$read" "$csecs" "$bounds" "${states:-–}" "$secs" "$mb"
  rm -f "$err" "$out" "$tm"
done
