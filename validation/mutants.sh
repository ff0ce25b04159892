#!/usr/bin/env bash
# Mutation testing of milank's core physics files with cargo-mutants (issue 21, item 2).
#
#   validation/mutants.sh [--shard K/N] [--timeout S] [--list] [FILE...]
#
# FILE: paths under crates/milank/src (default: the core files below). Each file's mutants
# are tested against the test targets that cover it (TESTS below), not the whole suite, so a
# mutant costs one incremental rebuild of the library and a few seconds of tests.
# --shard K/N (1 <= K <= N): the mutants i of each file with i % N == K - 1 (round-robin over
# cargo-mutants' listing order, so every shard is a uniform sample of every file).
# Resumable: each (file, shard) finished is kept in validation/mutants/runs/ and skipped on
# the next call; an interrupted one is run again from its start.
#
# The work happens in a git worktree of HEAD under target/mutants-worktree (its own target
# dir, profile `mutants` of Cargo.toml), never in the checkout you edit. Mutants are made in
# the package milank only (`--workspace` made cargo-mutants 27.1 hold 12 GB while it parsed
# the report crate), and tested with milank's unit tests and milank-cli's integration tests
# (TESTS); cargo-mutants' own
# baseline ignores --test-package, so it is skipped (the unmutated suite is CI's). Ends with
# the score over every finished shard of the files named, then one line for this call's
# shard alone:
#   caught C missed M unviable U timeout T
# and writes
# validation/mutants/summary.md (per file: caught / viable, with a 95% Wilson interval) and
# validation/mutants/missed.txt (every surviving mutant, as cargo-mutants names it).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

CORE=(
  orbit/disturbing.rs nbody/kepler.rs orbit/ll2.rs analysis/insolation.rs elements.rs
  orbit/rd4.rs analysis/cassini.rs spin/equations.rs orbit/laplace.rs nbody/coords.rs
  nbody/gr.rs analysis/libration.rs
)
# The integration tests (tests/<name>.rs) that exercise each file; the unit tests of the
# libraries (`--lib`: milank's own, e.g. elements.rs and rd4.rs) run for every file.
declare -A TESTS=(
  [orbit/disturbing.rs]="disturbing rd4"
  [nbody/kepler.rs]="nbody_kepler nbody_whfast"
  [orbit/ll2.rs]="laplace_lagrange rd4"
  [analysis/insolation.rs]="insolation"
  [elements.rs]="nbody_kepler nbody_whfast rd4 spin"
  [orbit/rd4.rs]="rd4"
  [analysis/cassini.rs]="cassini"
  [spin/equations.rs]="spin kepler62_spin"
  [orbit/laplace.rs]="laplace"
  [nbody/coords.rs]="nbody_whfast nbody_lanes"
  [nbody/gr.rs]="nbody_gr"
  [analysis/libration.rs]="cassini kepler62_spin"
)

SHARD="1/1"; TIMEOUT=300; LIST=0; FILES=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shard) SHARD="$2"; shift 2 ;;
    --timeout) TIMEOUT="$2"; shift 2 ;;
    --list) LIST=1; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    -*) echo "mutants.sh: unknown option $1" >&2; exit 2 ;;
    *) FILES+=("$1"); shift ;;
  esac
done
[ ${#FILES[@]} -gt 0 ] || FILES=("${CORE[@]}")
if ! [[ "$SHARD" =~ ^([0-9]+)/([0-9]+)$ ]] || [ "${BASH_REMATCH[1]}" -lt 1 ] \
   || [ "${BASH_REMATCH[1]}" -gt "${BASH_REMATCH[2]}" ]; then
  echo "mutants.sh: --shard $SHARD: expected K/N with 1 <= K <= N" >&2; exit 2
fi
K=${BASH_REMATCH[1]}; N=${BASH_REMATCH[2]}
for f in "${FILES[@]}"; do
  [ -f "crates/milank/src/$f" ] || { echo "mutants.sh: crates/milank/src/$f: no such file" >&2; exit 2; }
  [ -n "${TESTS[$f]:-}" ] || { echo "mutants.sh: $f: no test targets listed in TESTS" >&2; exit 2; }
done
command -v cargo-mutants >/dev/null || {
  echo "mutants.sh: cargo-mutants not found: cargo install cargo-mutants --locked" >&2; exit 2; }

if [ $LIST = 1 ]; then
  for f in "${FILES[@]}"; do
    printf "%6d  %s\n" "$(cargo mutants --list --package milank --file "crates/milank/src/$f" | wc -l)" "$f"
  done
  exit 0
fi

WT=$ROOT/target/mutants-worktree
RUNS=$ROOT/validation/mutants/runs
mkdir -p "$RUNS"
HEAD=$(git rev-parse HEAD)
if [ -d "$WT" ]; then
  git -C "$WT" checkout -q --detach "$HEAD" -- 2>/dev/null || git -C "$WT" checkout -q --detach "$HEAD"
  git -C "$WT" checkout -q -- .   # undo a mutant left by an interrupted run
else
  git worktree add -q --detach "$WT" "$HEAD"
fi

for f in "${FILES[@]}"; do
  key=$(echo "$f" | tr '/' '_' | sed 's/\.rs$//')
  done_dir=$RUNS/$key-shard-$K-of-$N
  if [ -f "$done_dir/outcomes.json" ]; then
    echo "== $f shard $K/$N: done before ($done_dir)"; continue
  fi
  tests=()
  for t in ${TESTS[$f]}; do tests+=(--test "$t"); done
  echo "== $f shard $K/$N: tests ${TESTS[$f]}"
  out=$WT/target/mutants-out/$key
  rm -rf "$out"; mkdir -p "$out"
  # cargo-mutants numbers shards from 0.
  (cd "$WT" && cargo mutants --in-place --no-shuffle \
      --package milank --file "crates/milank/src/$f" --shard "$((K - 1))/$N" --sharding round-robin \
      --test-package milank --test-package milank-cli --baseline skip --profile mutants \
      --timeout "$TIMEOUT" --output "$out" -- --lib "${tests[@]}") && rc=0 || rc=$?
  git -C "$WT" checkout -q -- .
  # cargo-mutants: 0 all caught, 2 some missed, 3 some timed out; else (1 usage, 4 the
  # unmutated tree failed its tests) nothing was measured and the pair is not kept.
  if [ $rc -ne 0 ] && [ $rc -ne 2 ] && [ $rc -ne 3 ]; then
    echo "mutants.sh: $f: cargo-mutants exit $rc, nothing measured (see $out/mutants.out/log)" >&2
  elif [ -f "$out/mutants.out/outcomes.json" ]; then
    rm -rf "$done_dir"; mkdir -p "$done_dir"
    for x in outcomes.json caught.txt missed.txt unviable.txt timeout.txt; do
      [ -f "$out/mutants.out/$x" ] && cp "$out/mutants.out/$x" "$done_dir/"
    done
  else
    echo "mutants.sh: $f: cargo-mutants wrote no outcomes (see $out)" >&2
  fi
done

python3 - "$RUNS" "$K" "$N" "${FILES[@]}" <<'EOF'
import json, math, os, sys
runs, k, n, files = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
def count(path):
    p = os.path.join(path)
    return sum(1 for l in open(p) if l.strip()) if os.path.exists(p) else 0
def wilson(c, v, z=1.96):
    if v == 0:
        return (float("nan"), float("nan"))
    p = c / v
    d = 1 + z * z / v
    m = (p + z * z / (2 * v)) / d
    h = z * math.sqrt(p * (1 - p) / v + z * z / (4 * v * v)) / d
    return (m - h, m + h)
rows, tot, missed = [], [0, 0, 0, 0], []
this = [0, 0, 0, 0]   # this call's shard only
for f in files:
    key = f.replace("/", "_")[:-3]
    # Every finished shard of this file (other calls' shards too: the sample grows).
    dirs = sorted(d for d in os.listdir(runs) if d.startswith(key + "-shard-"))
    c = m = u = t = 0
    for d in dirs:
        p = os.path.join(runs, d)
        got = [count(os.path.join(p, x + ".txt")) for x in ("caught", "missed", "unviable", "timeout")]
        c += got[0]; m += got[1]; u += got[2]; t += got[3]
        if d.endswith(f"-shard-{k}-of-{n}"):
            this = [a + b for a, b in zip(this, got)]
        if os.path.exists(os.path.join(p, "missed.txt")):
            missed += [l.rstrip("\n") for l in open(os.path.join(p, "missed.txt")) if l.strip()]
    rows.append((f, c, m, u, t, len(dirs)))
    for i, x in enumerate((c, m, u, t)):
        tot[i] += x
c, m, u, t = tot
lo, hi = wilson(c, c + m)
with open(os.path.join(runs, "..", "summary.md"), "w") as out:
    out.write("# Mutation score (validation/mutants.sh)\n\n")
    out.write("Caught / viable (caught + missed; a timeout counts as caught by cargo-mutants' "
              "convention only if listed so: here it is listed apart). 95% Wilson interval.\n\n")
    out.write("| file | caught | missed | unviable | timeout | score | 95% interval | shards |\n|---|---|---|---|---|---|---|---|\n")
    for f, c1, m1, u1, t1, s1 in rows:
        l1, h1 = wilson(c1, c1 + m1)
        sc = f"{c1 / (c1 + m1):.1%}" if c1 + m1 else "-"
        iv = f"[{l1:.1%}, {h1:.1%}]" if c1 + m1 else "-"
        out.write(f"| {f} | {c1} | {m1} | {u1} | {t1} | {sc} | {iv} | {s1} |\n")
    sc = f"{c / (c + m):.1%}" if c + m else "-"
    iv = f"[{lo:.1%}, {hi:.1%}]" if c + m else "-"
    out.write(f"| **all** | {c} | {m} | {u} | {t} | {sc} | {iv} | |\n")
with open(os.path.join(runs, "..", "missed.txt"), "w") as out:
    out.write("\n".join(missed) + ("\n" if missed else ""))
print(f"all finished shards of these files: caught {c} missed {m} unviable {u} timeout {t}"
      + (f", score {c / (c + m):.1%} [{lo:.1%}, {hi:.1%}]" if c + m else ""))
print("caught {} missed {} unviable {} timeout {}".format(*this))
EOF
