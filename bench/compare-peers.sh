#!/bin/bash
# Times cellsph and the peer SPH codes (SPlisHSPlasH, PySPH; ../shared/bench/peers) on the same
# 3-D dam break in one go, interleaved and repeated (these machines are noisy: compare ratios from
# one run), then the dam break at three sizes, the paper-resolution cell (one, and four side by
# side) and the default
# `harness simulate`, and writes reports/performance/README.md from the figures.
#
# Usage: bash bench/compare-peers.sh            (9-12 minutes once the peers are installed)
# Environment: PEERS (the peers' folder), PEER_VENV (their virtualenv; installed by the peers'
# setup.sh if missing), N (cube side, 27), REPEATS (5), OUT (figures, reports/performance/data),
# SIMULATE (1: also time the default harness simulate; 0 to skip), SCALING_REPEATS (10: repeats of the
# interleaved 1 -> 2 thread dam break, the target's estimator; its spread between repeats, 1.55-1.86x
# on one binary within minutes, is wider than the margin it is read against).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
PEERS="${PEERS:-$ROOT/../shared/bench/peers}"
V="${PEER_VENV:-/tmp/peer-venv}"
N="${N:-27}"
REPEATS="${REPEATS:-5}"
OUT="${OUT:-$ROOT/reports/performance/data}"
SIMULATE="${SIMULATE:-1}"
SCALING_REPEATS="${SCALING_REPEATS:-10}"
SCRATCH="$(mktemp -d)"
trap 'rm -rf "$SCRATCH"' EXIT

[ -d "$PEERS" ] || { echo "error: peers not found at $PEERS (set PEERS)" >&2; exit 2; }
[ -x "$V/bin/python" ] || PEER_VENV="$V" bash "$PEERS/setup.sh"
(cd "$ROOT" && cargo build --release --bin harness)
H="$ROOT/target/release/harness"
rm -rf "$OUT" && mkdir -p "$OUT"

python3 - "$OUT/machine.json" <<'PY'
import json, os, platform, subprocess, sys, datetime
def sh(c):
    try:
        return subprocess.run(c, shell=True, capture_output=True, text=True).stdout.strip()
    except Exception:
        return ''
model = [l.split(':', 1)[1].strip() for l in sh('lscpu').splitlines() if l.startswith('Model name')]
json.dump({'date': datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds'),
           'cpu': model[0] if model else platform.processor(), 'cores': os.cpu_count(),
           'memory': sh("free -g | awk '/Mem:/{print $2}'") + ' GiB', 'kernel': platform.release(),
           'rustc': sh('rustc --version'), 'python': platform.python_version(),
           'cellsph_rev': sh('git -C "%s" rev-parse --short HEAD' % os.path.dirname(os.path.dirname(sys.argv[1])))},
          open(sys.argv[1], 'w'), indent=1)
PY

echo "== warming the PySPH compile cache"
(cd "$SCRATCH" && OMP_NUM_THREADS=1 "$V/bin/python" "$PEERS/pysph_db_box.py" --openmp --nside 6 --max-steps 3 \
    --kern cubic --hdx 1.0 --nlayers 2 --disable-output -d "$SCRATCH/warm" > /dev/null 2>&1)
echo "== warming the SPlisHSPlasH volume-map cache"
(cd "$SCRATCH" && LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0 OMP_NUM_THREADS=2 "$V/bin/python" \
    "$PEERS/splash_bench.py" --nside "$N" --steps 12 --method wcsph --boundary volmap > /dev/null 2>&1)

for rep in $(seq 1 "$REPEATS"); do
  for th in 1 2; do
    echo "== repeat $rep, $th thread(s), n = $N"
    "$H" bench dam-break --n "$N" --steps 150 --threads "$th" --summary json > "$OUT/dam_cellsph_n${N}_t${th}_r${rep}.json"
    for b in akinci volmap; do
      (cd "$SCRATCH" && LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0 OMP_NUM_THREADS=$th "$V/bin/python" \
        "$PEERS/splash_bench.py" --nside "$N" --steps 150 --method wcsph --boundary $b \
        --json "$OUT/dam_splash-${b}_n${N}_t${th}_r${rep}.json" > "$SCRATCH/splash.log" 2>&1) \
        || { echo "SPlisHSPlasH failed:"; tail -5 "$SCRATCH/splash.log"; }
    done
    (cd "$SCRATCH" && OMP_NUM_THREADS=$th "$V/bin/python" "$PEERS/pysph_db_box.py" --openmp --nside "$N" \
      --max-steps 70 --kern cubic --hdx 1.0 --nlayers 2 --disable-output -d "$SCRATCH/pysph" \
      --json "$OUT/dam_pysph_n${N}_t${th}_r${rep}.json" > "$SCRATCH/pysph.log" 2>&1) \
      || { echo "PySPH failed:"; tail -5 "$SCRATCH/pysph.log"; }
  done
done

echo "== cellsph 1 -> 2 threads, interleaved: one scene stepped in alternating 1- and 2-thread blocks"
for rep in $(seq 1 "$SCALING_REPEATS"); do
  "$H" bench dam-break --n "$N" --steps 600 --blocks 10 --threads 2 --scaling --summary json \
    > "$OUT/interleaved_dam_n${N}_t2_r${rep}.json"
done
for cells in 1 4; do
  "$H" bench cell --cells $cells --steps 1000 --blocks 10 --warmup 4000 --threads 2 --scaling --summary json \
    > "$OUT/interleaved_cell_c${cells}_t2.json"
done
# once more with every phase timed: where the speed-up is lost (not the target's estimator)
"$H" bench dam-break --n "$N" --steps 600 --blocks 10 --threads 2 --scaling --profile --summary json \
  > "$OUT/phases_dam_n${N}_t2.json"

echo "== cellsph dam break at three sizes"
for rep in $(seq 1 "$REPEATS"); do
  for n in 17 27 46; do
    for th in 1 2; do
      "$H" bench dam-break --n $n --steps 150 --threads $th --summary json > "$OUT/scale_n${n}_t${th}_r${rep}.json"
    done
  done
done

echo "== the paper-resolution cell, and four of them"
for cells in 1 4; do
  for th in 1 2; do
    "$H" bench cell --cells $cells --steps 1000 --warmup 4000 --threads $th --summary json \
      > "$OUT/cell_c${cells}_t${th}.json"
  done
done
if [ "$SIMULATE" = 1 ]; then
  echo "== the default harness simulate (2 threads)"
  "$H" simulate --threads 2 --force --out "$SCRATCH/runs" --summary json > "$OUT/simulate_t2.json" || true
fi

python3 "$ROOT/bench/performance_report.py" "$OUT" > "$ROOT/reports/performance/README.md"
echo "wrote $ROOT/reports/performance/README.md"
