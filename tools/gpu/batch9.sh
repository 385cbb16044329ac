#!/usr/bin/env bash
# Why the filament at the paper's resolution (L/dx = 106.7) stops at t = 0.345 on CUDA (batch7):
# short runs to t = 1.2, one GPU job at a time: the base case with fields every 0.02 from the
# start (the last good state is written at the stop), a gentle start (fluid at rest, inflow
# ramped over 1 L/U0), stronger density diffusion, half the time step, a lower Mach number.
#   tools/gpu/batch9.sh $OUT SECONDS
set -uo pipefail
OUT=${1:-/tmp/out}; mkdir -p "$OUT"
C=$PWD/.carry/gpu
export LD_LIBRARY_PATH=$C/lib FFSI_SOURCE_DIR=$PWD OMP_WAIT_POLICY=passive PYTHON=python3
DEADLINE=$((SECONDS + ${2:-200}))
L=$OUT/batch9.log
base() { sed -e "s/^resolution: .*/resolution: 106.7/" -e "s/^end_time: .*/end_time: 1.2/" \
    -e "s/field_interval: [0-9.]*/field_interval: $1/" cases/filament.case; }
v() {  # v NAME FIELD_INTERVAL SED_EXPR...
  local name=$1 fi=$2; shift 2; local f=/tmp/f107_$name.case
  base $fi > $f; for e in "$@"; do sed -i "$e" $f; done
  local l=$((DEADLINE - 20 - SECONDS)); [ $l -lt 15 ] && { echo "$name: no time left"; return; }
  local t0=$SECONDS; rm -rf /tmp/r_$name
  OMP_NUM_THREADS=4 timeout -k 5 $l $C/bin/ffsi run $f --out /tmp/r_$name --backend cuda > /tmp/r_$name.log 2>&1
  echo "$name: rc=$? wall=$((SECONDS - t0)) s; $(grep -h 'outside\|done' /tmp/r_$name.log /tmp/r_$name/fluid.log 2>/dev/null | head -2 | tr '\n' ' ')"
  tail -1 /tmp/r_$name/fluid/filament_series.csv
}
{
  nvidia-smi --query-gpu=name --format=csv,noheader
  v base 0.02
  v ramp 0 "s/velocity: \[1, 0\] }/velocity: [0, 0] }/" "s/inflow { axis: 0 face: LO velocity: 1 }/inflow { axis: 0 face: LO velocity: 1 ramp_time: 1 }/"
  v delta02 0 "s/^  sound_speed: 10$/  sound_speed: 10\n  delta_sph: 0.2/"
  v cfl0125 0 "s/^  sound_speed: 10$/  sound_speed: 10\n  cfl: 0.125/"
  v c20 0 "s/^  sound_speed: 10$/  sound_speed: 20/"
} > "$L" 2>&1
sel=$(ls /tmp/r_base/fluid/fields/ 2>/dev/null | sort -t_ -k2 -n | tail -2 | sed "s|^|r_base/fluid/fields/|")
tar czf $OUT/f107.tgz -C /tmp $(cd /tmp && ls -d r_*.log r_*/fluid/filament_series.csv r_*/fluid.log r_*/shell/tip.csv 2>/dev/null) $sel 2>/dev/null
cat "$L"; ls -la $OUT
