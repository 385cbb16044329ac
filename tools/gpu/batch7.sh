#!/usr/bin/env bash
# GPU call after batch5 (2026-12-12): batch5 ran its phase-C jobs side by side on the one GPU
# and time-slicing slowed each ~10x (the L/dx = 53 filament fell from 290 to ~25 steps/s), so
# here every GPU job runs alone, one after another, while the CPU-only cavity uses the
# machine's cores beside them.
#   tools/gpu/batch7.sh $OUT SECONDS
#   1 Taylor-Green CPU vs CUDA, step by step (test_fluid_gpu, and with expf for __expf)
#   2 cavity_re100 100^2 on the CPU (8 threads), in the background
#   3 cylinder_re100 at D/dx = 40 on CUDA (at most 240 s)
#   4 the coupled filament at L/dx = 106.7 to tU0/L = 30 on CUDA until the deadline, with a
#     coordinated checkpoint every 60 s: tools/gpu/batch8.sh resumes it (ffsi run --restart)
#     when the next call finds the machine still warm
set -uo pipefail
OUT=${1:-/tmp/out}; mkdir -p "$OUT"
C=$PWD/.carry/gpu
export LD_LIBRARY_PATH=$C/lib FFSI_SOURCE_DIR=$PWD OMP_WAIT_POLICY=passive PYTHON=python3
DEADLINE=$((SECONDS + ${2:-540}))
L=$OUT/batch7.log
step() { echo "## $1 (t=$SECONDS s)"; }
left() { echo $((DEADLINE - 25 - SECONDS)); }
mk() {  # mk RES END FIELD_INTERVAL -> case path
  local f=/tmp/fil_$1_$2.case
  sed -e "s/^resolution: .*/resolution: $1/" -e "s/^end_time: .*/end_time: $2/" \
      -e "s/field_interval: [0-9.]*/field_interval: $3/" \
      -e "s/^coupling {/coupling {\n  checkpoint_every_seconds: 60/" cases/filament.case > $f; echo $f; }
run() {  # run NAME RES END FI BACKEND
  local dir=/tmp/run_$1; rm -rf $dir
  local l=$(left); [ $l -lt 20 ] && { echo "$1: no time left"; return; }
  local t0=$SECONDS
  OMP_NUM_THREADS=4 timeout -k 10 $l $C/bin/ffsi run "$(mk $2 $3 $4)" --out $dir --backend $5 > $dir.log 2>&1
  echo "$1: rc=$? wall=$((SECONDS - t0)) s (started t=$t0); $(tail -3 $dir.log | tr '\n' ' ')"
  tail -1 $dir/fluid/filament_series.csv
}
{
  step machine; nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
  step "Taylor-Green CPU vs CUDA"; OMP_NUM_THREADS=8 timeout 120 $C/tests/test_fluid_gpu 2>&1 | tail -22
  step "same, device expf"; OMP_NUM_THREADS=8 timeout 120 $C/tests/test_fluid_gpu_precise_exp 2>&1 | tail -22
} > "$L" 2>&1
OMP_NUM_THREADS=8 FFSI_BACKEND=cpu tools/gpu/validate_gpu.sh /tmp/vcpu $(left) cavity_re100 > /tmp/vcpu.log 2>&1 &
CAV=$!
{
  step "cylinder_re100 D/dx=40, cuda"; l=$(left); tools/gpu/validate_gpu.sh /tmp/vout $((l < 240 ? l : 240)) cylinder_re100 2>&1 | tail -3
  step "filament L/dx=106.7 to t=30, cuda, until the deadline"; run f107 106.7 30 1.6 cuda
  step "waiting for the CPU cavity"; wait $CAV; cat /tmp/vcpu/validate_gpu.log
  step "all done"
} >> "$L" 2>&1
tar czf $OUT/validate.tgz -C /tmp vout vcpu vcpu.log 2>/dev/null
for r in f107; do
  [ -d /tmp/run_$r ] || continue
  sel=$(ls /tmp/run_$r/fluid/fields/ 2>/dev/null | sort -t_ -k2 -n | sed -n '16,17p' | sed "s|^|run_$r/fluid/fields/|")
  tar czf $OUT/$r.tgz -C /tmp run_$r.log run_$r/fluid/filament_series.csv run_$r/fluid/diagnostics.csv \
      run_$r/shell/tip.csv run_$r/coupling_steps.csv run_$r/fluid.log run_$r/shell.log run_$r/coupler.log \
      run_$r/metrics.json run_$r/postprocess.log $sel 2>/dev/null
done
cat "$L"; ls -la $OUT
