#!/usr/bin/env bash
# Follows batch7.sh on a machine that is still warm: resumes its L/dx = 106.7 filament from the
# last coordinated checkpoint (ffsi run --restart) until it ends or the deadline comes; on a fresh
# machine (no /tmp/run_f107) it runs the L/dx = 53 filament from the start instead.
#   tools/gpu/batch8.sh $OUT SECONDS
set -uo pipefail
OUT=${1:-/tmp/out}; mkdir -p "$OUT"
C=$PWD/.carry/gpu
export LD_LIBRARY_PATH=$C/lib FFSI_SOURCE_DIR=$PWD OMP_WAIT_POLICY=passive PYTHON=python3
DEADLINE=$((SECONDS + ${2:-300}))
L=$OUT/batch8.log
l=$((DEADLINE - 25 - SECONDS))
{
  nvidia-smi --query-gpu=name --format=csv,noheader
  if [ -f /tmp/run_f107/checkpoint/manifest.json ]; then
    r=f107; echo "## resuming f107: $(cat /tmp/run_f107/checkpoint/manifest.json | tr -d '\n' | head -c 300)"
    OMP_NUM_THREADS=4 timeout -k 10 $l $C/bin/ffsi run --restart /tmp/run_f107 > /tmp/run_f107.resume.log 2>&1
    echo "rc=$? $(tail -3 /tmp/run_f107.resume.log | tr '\n' ' ')"
  else
    r=f53; echo "## no f107 checkpoint here (fresh machine): f53 from the start"
    sed -e "s/^resolution: .*/resolution: 53/" -e "s/field_interval: [0-9.]*/field_interval: 0.8/" cases/filament.case > /tmp/f53.case
    OMP_NUM_THREADS=4 timeout -k 10 $l $C/bin/ffsi run /tmp/f53.case --out /tmp/run_f53 > /tmp/run_f53.log 2>&1
    echo "rc=$? $(tail -3 /tmp/run_f53.log | tr '\n' ' ')"
  fi
  tail -1 /tmp/run_$r/fluid/filament_series.csv
} > "$L" 2>&1
sel=$(ls /tmp/run_$r/fluid/fields/ 2>/dev/null | sort -t_ -k2 -n | tail -2 | sed "s|^|run_$r/fluid/fields/|")
tar czf $OUT/$r.tgz -C /tmp run_$r.log $(ls /tmp | grep "^run_$r.resume.log") run_$r/fluid/filament_series.csv \
    run_$r/fluid/diagnostics.csv run_$r/shell/tip.csv run_$r/coupling_steps.csv run_$r/fluid.log \
    run_$r/shell.log run_$r/coupler.log run_$r/metrics.json run_$r/postprocess.log $sel 2>/dev/null
cat "$L"; ls -la $OUT
