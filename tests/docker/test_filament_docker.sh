#!/usr/bin/env bash
# test_filament_docker.sh BUILD_DIR: the CI-size filament in three containers
# (docker/run_filament.sh: over a unix socket with no network, then over the host's loopback)
# against the same executables run on the host by `ffsi run` (no containers), same case, same
# run id, same OpenMP thread count. Expected bit-identical: the CPU backend is deterministic
# (stable sorts, per-particle sums, fixed reduction order) and the binaries are the same files
# (checked by sha256 inside the images), so any difference is the containers' doing (other
# run-time libraries, another transport). Compared exactly (tolerance 0):
#   fluid/filament_series.csv and shell/tip.csv byte for byte (tip position, forces, dt),
#   the physics columns of fluid/diagnostics.csv and step,time,dt of coupling_steps.csv,
#   every dataset of the last fluid and shell snapshot.
# Also: the fluid binary has the CUDA backend in it (its --help), and the containers had no
# network (ipc) or the host's (tcp), never a bridge.
# Label `docker` (ctest -L docker): not in `./run test` (no Docker engine in CI). Needs a Docker
# engine, docker-compose, and for the first image build root, debootstrap and a Debian archive
# in the host's apt sources (or FFSI_DEBIAN_MIRROR).
# Work directory: $FFSI_DOCKER_WORK or BUILD_DIR/docker (images are rebuilt from it).
# Exit 0 pass, 1 fail, 77 skipped (no engine).
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=$1
export FFSI_DOCKER_WORK=${FFSI_DOCKER_WORK:-$BUILD/docker}
W=$FFSI_DOCKER_WORK/test
THREADS=${OMP_NUM_THREADS:-2}
export OMP_NUM_THREADS=$THREADS FFSI_RUN_ID=filament-docker-test
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
command -v docker >/dev/null || skip "no docker client"
docker info >/dev/null 2>&1 || skip "no Docker engine answers"
command -v docker-compose >/dev/null || skip "no docker-compose"
rm -rf "$W"
mkdir -p "$W"

# 1. Images and the run in containers, over ipc (no network) and over loopback tcp.
"$ROOT/docker/run_filament.sh" --out "$W/ipc" || fail "run_filament.sh (ipc)"
"$ROOT/docker/run_filament.sh" --out "$W/tcp" --transport tcp || fail "run_filament.sh (tcp)"
BIN=$FFSI_DOCKER_WORK/build/bin

# 2. The same files in the images as on the host.
for x in fluid:ffsi-fluid shell:ffsi-shell coupler:ffsi-coupler; do
  img=ffsi/${x%%:*} exe=${x##*:}
  a=$(docker run --rm --network none --entrypoint sha256sum "$img" "/usr/local/bin/$exe" | cut -d' ' -f1)
  b=$(sha256sum "$BIN/$exe" | cut -d' ' -f1)
  [ "$a" = "$b" ] || fail "$img: /usr/local/bin/$exe is not $BIN/$exe"
done
help=$(docker run --rm --network none ffsi/fluid --help)
echo "$help" | grep -q "backends in this build: cpu, cuda" || fail "no CUDA backend in ffsi/fluid: $help"
for s in coupler fluid shell; do
  grep -qx "$s none" "$W/ipc/network_mode.txt" || fail "ipc run: $(cat "$W/ipc/network_mode.txt")"
  grep -qx "$s host" "$W/tcp/network_mode.txt" || fail "tcp run: $(cat "$W/tcp/network_mode.txt")"
done

# 3. The same executables on the host, through the launcher.
t0=$(date +%s%N)
FFSI_SOURCE_DIR=$ROOT OMP_WAIT_POLICY=passive "$BIN/ffsi" run "$ROOT/cases/filament.case" --ci \
  --out "$W/host" > "$W/host.log" 2>&1 || { tail -5 "$W/host.log"; fail "host run"; }
t1=$(date +%s%N)
echo "host run (ffsi run, same binaries): $(( (t1 - t0) / 1000000 )) ms"
grep -h '^run ' "$FFSI_DOCKER_WORK/times.txt" | sed 's/^/containers (last, tcp): /'

# 4. Compared exactly.
for run in ipc tcp; do
  for f in fluid/filament_series.csv shell/tip.csv; do
    cmp -s "$W/$run/$f" "$W/host/$f" || {
      /usr/bin/python3 "$ROOT/tools/regression/compare_series.py" "$W/$run/$f" "$W/host/$f" \
        --rtol 0 --atol 0
      fail "$run: $f differs from the host run"; }
  done
  /usr/bin/python3 "$ROOT/tools/regression/compare_series.py" "$W/$run/fluid/diagnostics.csv" \
    "$W/host/fluid/diagnostics.csv" --rtol 0 --atol 0 --columns \
    t_star,guard_hits,min_gap,step_guard_hits,step_crossings,cd_viscous,cl_viscous ||
    fail "$run: diagnostics.csv differs"
  /usr/bin/python3 "$ROOT/tools/regression/compare_series.py" "$W/$run/coupling_steps.csv" \
    "$W/host/coupling_steps.csv" --rtol 0 --atol 0 --columns step,time,dt ||
    fail "$run: coupling_steps.csv differs"
  /usr/bin/python3 - "$W/$run" "$W/host" <<'EOF' || fail "$run: last snapshots differ"
import glob, os, sys
import h5py, numpy as np
a, b = sys.argv[1:3]
for part in ("fluid", "shell"):
    last = sorted(glob.glob(os.path.join(b, part, "fields", part + "_*.h5")))[-1]
    name = os.path.relpath(last, b)
    with h5py.File(os.path.join(a, name)) as x, h5py.File(last) as y:
        keys = []
        y.visit(lambda k: keys.append(k) if isinstance(y[k], h5py.Dataset) else None)
        assert keys, name
        for k in keys:
            if not np.array_equal(x[k][()], y[k][()]):
                print("%s: %s differs" % (name, k))
                sys.exit(1)
        print("%s: %d datasets identical (%s)" % (name, len(keys), ", ".join(keys)))
EOF
done
rows=$(( $(wc -l < "$W/host/fluid/filament_series.csv") - 1 ))
echo "PASS: containers (ipc, tcp) and host bit-identical over $rows steps"
