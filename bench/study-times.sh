#!/bin/bash
# Times the paper's six studies (issue 24) at the paper's resolution on this machine, one after the
# other, each with `harness run --jobs 2 --threads 1` into a scratch folder, and summarises their wall
# times and headline results (bench/study_summary.py) as reports/performance/studies/NAME.json, which
# bench/performance_report.py sets side by side with the other files there. About 45-60 minutes.
#
# Usage: bash bench/study-times.sh NAME LABEL
#   NAME   the file name (e.g. after), LABEL what the figures are (e.g. "after (abc1234)")
# Environment: HARNESS (the binary; default target/release/harness, built here), OUT (the runs'
# folder; default a scratch folder, removed at the end), JOBS (2), THREADS (1), PY (a python with
# pyarrow; default python3).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
NAME="${1:?usage: study-times.sh NAME LABEL}"
LABEL="${2:?usage: study-times.sh NAME LABEL}"
JOBS="${JOBS:-2}"
THREADS="${THREADS:-1}"
PY="${PY:-python3}"
"$PY" -c 'import pyarrow' || { echo "error: $PY has no pyarrow (pip install pyarrow, or set PY)" >&2; exit 2; }
if [ -z "${HARNESS:-}" ]; then
  (cd "$ROOT" && cargo build --release --bin harness)
  HARNESS="$ROOT/target/release/harness"
fi
if [ -z "${OUT:-}" ]; then
  OUT="$(mktemp -d)"
  trap 'rm -rf "$OUT"' EXIT
fi
TIMES="$OUT/times"
: > "$TIMES"
for s in permeability smoothing-length resolution stability ablation aggregates; do
  echo "== $s"
  t0=$(date +%s.%N)
  rc=0
  "$HARNESS" run "$ROOT/experiments/$s.toml" --jobs "$JOBS" --threads "$THREADS" --out "$OUT" --quiet || rc=$?
  t1=$(date +%s.%N)
  echo "$s rc=$rc $("$PY" -c "print($t1 - $t0)") s $(date -u +%T) $t0 $t1" >> "$TIMES"
done
mkdir -p "$ROOT/reports/performance/studies"
"$PY" "$ROOT/bench/study_summary.py" "$OUT" "$TIMES" "$LABEL" > "$ROOT/reports/performance/studies/$NAME.json"
echo "wrote reports/performance/studies/$NAME.json"
