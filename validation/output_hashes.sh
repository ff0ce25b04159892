#!/usr/bin/env bash
# Hashes the outputs of every shipped case under every orbit model (and of `map` and
# `compare`), so that a refactoring can show it changed no number: run it before and after
# and diff the two files. Run times, the git commit and other volatile fields are removed
# from the JSON and Markdown outputs before hashing; every CSV and SVG is hashed as written.
#
#   validation/output_hashes.sh OUT.txt [MILANK_BINARY]
#
# Secular runs cover each case's own span; N-body runs are shortened (the full spans are the
# validation suite's) so that the whole script takes ~5 min on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out_file=$1
bin=${2:-target/release/milank}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
strip_json() {
  python3 - "$1" <<'PY'
import json, sys, re
vol = re.compile(r"(run_time|_time_s$|time_s$|commit|version|case_file|^file$|seconds|^provenance$|^derived$)")
def clean(v):
    if isinstance(v, dict):
        return {k: clean(x) for k, x in v.items() if not vol.search(k)}
    if isinstance(v, list):
        return [clean(x) for x in v]
    return v
print(json.dumps(clean(json.load(open(sys.argv[1]))), sort_keys=True))
PY
}
hash_dir() {
  local label=$1 dir=$2
  for f in $(cd "$dir" && ls | grep -vx "case.toml" | sort); do
    case "$f" in
      *.json) h=$(strip_json "$dir/$f" | sha256sum | cut -c1-16) ;;
      *.md) h=$(grep -viE 'time|commit|version|[0-9.]+ s\b' "$dir/$f" | sha256sum | cut -c1-16) ;;
      *) h=$(sha256sum < "$dir/$f" | cut -c1-16) ;;
    esac
    echo "$label/$f $h"
  done
}
: > "$out_file"
nbody_years() {
  case "$1" in
    mars_past) echo -20000 ;;
    solar_system|earth_*) echo 20000 ;;
    *) echo 5000 ;;
  esac
}
is_tides() { grep -q '^\[tides\]' "$1"; }
for c in validation/cases/*.toml; do
  stem=$(basename "$c" .toml)
  if is_tides "$c"; then
    rc=0
    "$bin" tides "$c" --out "$work/$stem.tides" --quiet 2> "$work/stderr" || rc=$?
    echo "tides/$stem exit $rc" >> "$out_file"
    [ ! -d "$work/$stem.tides" ] || hash_dir "tides/$stem" "$work/$stem.tides" >> "$out_file"
    continue
  fi
  for m in ll2 rd4 nbody; do
    args=(run "$c" --out "$work/$stem.$m" --model "$m" --quiet)
    if [ "$m" = nbody ]; then
      args+=(--years "$(nbody_years "$stem")" --output-years 100)
    elif [ "$stem" = mars_past ]; then
      args+=(--years -1000000)
    fi
    rc=0
    "$bin" "${args[@]}" 2> "$work/stderr" || rc=$?
    echo "run/$stem.$m exit $rc" >> "$out_file"
    { grep -v '^milank: ' "$work/stderr" || true; } | sha256sum | sed "s|^|run/$stem.$m stderr |" | cut -c1-60 >> "$out_file"
    [ ! -d "$work/$stem.$m" ] || hash_dir "run/$stem.$m" "$work/$stem.$m" >> "$out_file"
  done
done
one_map() {
  local label=$1; shift
  local rc=0
  "$bin" map "$@" --out "$work/$label" --quiet 2> "$work/stderr" || rc=$?
  echo "$label exit $rc" >> "$out_file"
  if [ -d "$work/$label" ]; then hash_dir "$label" "$work/$label" >> "$out_file"; fi
}
one_map map validation/cases/kepler62_A.toml --body f --periods 0.5:2:6 --obliquities 0:30:4
one_map map_ll2 validation/cases/tsys.toml --body planet2 --model ll2 --periods 0.5:2:5 --obliquities 10:30:3 --psi-plus-longa 180 --years 100000
rc=0
"$bin" compare validation/cases/kepler62_A_small.toml --out "$work/cmp" --years 20000 --output-years 50 --quiet || rc=$?
echo "compare exit $rc" >> "$out_file"
hash_dir compare "$work/cmp" >> "$out_file"
for c in validation/cases/*.toml; do
  stem=$(basename "$c" .toml)
  ! is_tides "$c" || continue
  echo "eigen/$stem $("$bin" eigen "$c" 2>/dev/null | sha256sum | cut -c1-16)" >> "$out_file"
done
"$bin" cassini validation/cases/kepler62_A.toml --body f --approx | sha256sum | sed 's|^|cassini |' | cut -c1-30 >> "$out_file"
"$bin" spectrum "$work/kepler62_A.rd4" --body f | sha256sum | sed 's|^|spectrum |' | cut -c1-30 >> "$out_file"
echo "wrote $out_file ($(wc -l < "$out_file") lines)"
