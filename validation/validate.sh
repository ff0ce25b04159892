#!/usr/bin/env bash
# The full-length validation suite (opt-in; not run by CI): every #[ignore]d test, i.e.
# - Mars's obliquity over the past 10 Myr (N-body and RD4) against La2004 and the outer
#   solar-system fundamental frequencies (tests/validation_mars.rs, ~6-8 min on the default lane map), and the
#   frequencies again over 20 Myr on the SIMD-lane map (~6 min);
# - Kepler-62 at e, i / 10: all N-body frequencies against LL2 (~4 min);
# - Kepler-62 A with GR on every planet, 330 kyr: N-body vs REBOUND WHFast (~10 min);
# - the 1e5-yr N-body energy tests (Sun + 8 planets, Kepler-62; ~2 min).
# Writes target/validation/report.md with every measured line and the time it took.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p target/validation
log=target/validation/log.txt
start=$(date +%s)
status=0
cargo test --release -- --ignored --nocapture --test-threads=1 2>&1 | tee "$log" || status=$?
end=$(date +%s)
{
  echo "# milank validation suite"
  echo
  echo "Run $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(nproc) cores, commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown); took $((end - start)) s; exit status $status."
  echo
  echo '## Results'
  echo
  grep -E '^test .* (ok|FAILED)$' "$log" | sed 's/^/- /' || true
  echo
  echo '## Measured'
  echo
  echo '```'
  grep -vE '^(test |running |$|\s+Running|\s+Compiling|\s+Finished|test result)' "$log" | grep -E 'Mars|La2004|REBOUND|RMS|energy|mode|of (Jupiter|Saturn|Uranus|Neptune)|max' || true
  echo '```'
} > target/validation/report.md
echo "report: target/validation/report.md ($((end - start)) s)"
exit $status
