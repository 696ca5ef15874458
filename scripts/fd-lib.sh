# Sourced (not run) by the scripts that set `gsd plan` beside Fast Downward's astar(lmcut()).
# Fast Downward runs from the environment ../shared/tools/fd-check installs (run it once
# first), called directly so that its log gives the expansions.

# Finds the driver; sets FD_PYTHON, FD_DRIVER and FD_WORK (a scratch folder: the caller
# removes it). Exits 2 where Fast Downward is not installed.
fd_setup() {
  local venv=${GSD_FD_VENV:-$HOME/.cache/gsd-fd-venv}
  FD_PYTHON=$venv/bin/python
  FD_DRIVER=$(ls "$venv"/lib/python3*/site-packages/up_fast_downward/downward/fast-downward.py 2>/dev/null | head -n1)
  [[ -n $FD_DRIVER ]] || { echo "Fast Downward not installed: run ../shared/tools/fd-check once" >&2; exit 2; }
  FD_WORK=$(mktemp -d)
}

# Wall seconds since START (from `date +%s.%N`), two decimals.
seconds_since() { python3 -c "print(f'{$(date +%s.%N)-$1:.2f}')"; }

# gsd_plan_cells BINARY DOMAIN PROBLEM HEURISTIC: `cost | expansions | seconds` of
# `gsd plan --json`, 60 s at most (`–` where it gives none).
gsd_plan_cells() {
  local start j c e t
  start=$(date +%s.%N)
  j=$(timeout 60 "$1" plan "$2" "$3" --heuristic "$4" --json 2>/dev/null || echo '{}')
  t=$(seconds_since "$start")
  read -r c e < <(python3 -c 'import json,sys; t=sys.stdin.read().strip(); d=json.loads(t or "{}"); print(d.get("cost","–"), d.get("expanded","–"))' <<<"$j")
  echo "$c | $e | $t"
}

# fd_cells DOMAIN PROBLEM: the same for Fast Downward's astar(lmcut()), 60 s at most; the
# cost is `none` where it proves there is no plan.
fd_cells() {
  local start fd c e t
  start=$(date +%s.%N)
  fd=$(cd "$FD_WORK" && timeout 60 "$FD_PYTHON" "$FD_DRIVER" --plan-file "$FD_WORK/plan" \
    "$1" "$2" --search "astar(lmcut())" 2>&1 || true)
  t=$(seconds_since "$start")
  c=$( (grep -m1 -o 'Plan cost: [0-9]*' <<<"$fd" || true) | cut -d' ' -f3)
  if grep -q 'provably unsolvable\|Completely explored' <<<"$fd"; then c=none; fi
  c=${c:-–}
  e=$( (grep -o 'Expanded [0-9]* state' <<<"$fd" || true) | tail -1 | cut -d' ' -f2)
  echo "$c | ${e:-–} | $t"
}
