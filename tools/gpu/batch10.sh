#!/usr/bin/env bash
# GPU call of the sixth session (2026-12-12), one GPU job at a time:
#   1 the GPU tests: core backend, Taylor-Green CPU vs CUDA, the k-epsilon channel CPU vs CUDA
#     (new), open boundaries CPU vs CUDA
#   2 bench_fluid on CUDA at 100k and 400k particles, laminar and with k-epsilon (the model's
#     cost per step on the GPU)
#   3 channel_kepsilon (Re_b 20,000, delta/dx = 20, t = 300) on CUDA, at most 220 s: the k-eps
#     channel against the CPU's metrics (never run on CUDA before)
#   4 cylinder_re100 at D/dx = 40 on CUDA to t = 120 (owed since the fourth session), until the
#     deadline
#   tools/gpu/batch10.sh $OUT SECONDS
set -uo pipefail
OUT=${1:-/tmp/out}; mkdir -p "$OUT"
C=$PWD/.carry/gpu
export LD_LIBRARY_PATH=$C/lib FFSI_SOURCE_DIR=$PWD OMP_WAIT_POLICY=passive PYTHON=python3
DEADLINE=$((SECONDS + ${2:-540}))
L=$OUT/batch10.log
step() { echo "## $1 (t=$SECONDS s)"; }
left() { echo $((DEADLINE - 25 - SECONDS)); }
{
  step machine; nvidia-smi --query-gpu=name,memory.total,driver_version,clocks.max.sm --format=csv,noheader
  for t in test_core_backend_gpu test_fluid_gpu test_k_epsilon_gpu test_fluid_open_boundaries_gpu; do
    step $t; OMP_NUM_THREADS=8 timeout 120 $C/tests/$t 2>&1 | tail -25
  done
  for ke in 0 1; do
    step "bench_fluid cuda, k-epsilon $ke"
    timeout 90 $C/bin/bench_fluid --backend cuda --n 100000,400000 --steps 200 --k-epsilon $ke 2>&1 | tail -12
  done
  step "channel_kepsilon, cuda"; l=$(left)
  tools/gpu/validate_gpu.sh /tmp/vout $((l < 220 ? l : 220)) channel_kepsilon 2>&1 | tail -3
  grep -A17 "^metric " /tmp/vout/channel_kepsilon.out; tail -2 /tmp/vout/channel_kepsilon.out
  step "cylinder_re100 D/dx=40, cuda"; l=$(left)
  tools/gpu/validate_gpu.sh /tmp/vout $l cylinder_re100 2>&1 | tail -3
  step "all done"
} > "$L" 2>&1
tar czf $OUT/validate.tgz -C /tmp vout 2>/dev/null
cat "$L"; ls -la $OUT
