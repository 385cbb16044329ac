#!/usr/bin/env bash
# Builds the container images and runs the CI-size filament (cases/filament.case --ci:
# L/dx = 10, tU0/L = 1) with the coupler, the fluid and the shell in three containers.
#   docker/run_filament.sh [--out DIR] [--transport ipc|tcp] [--images-only] [--rebuild]
#                          [--no-containers]
#     --out DIR        run directory on the host (default build-docker/run)
#     --transport ipc  (default) no network in the containers at all; a unix socket in DIR
#     --transport tcp  the host's network namespace, tcp://127.0.0.1:$FFSI_DOCKER_PORT (5570)
#     --images-only    build the images, do not run
#     --rebuild        remake the base image from Debian's archive and rebuild everything
#     --no-containers  the same three command lines with the same executables (build-docker/
#                      build/bin), environment and socket, started on the host: the reference
#                      for the run time (builds nothing; the images must have been built)
# Images: ffsi/debian:12 (debootstrap of Debian 12 from the archive this host's apt sources
# name, or FFSI_DEBIAN_MIRROR; the script stops, saying so, when there is neither; then docker
# import: no registry needed), ffsi/build, ffsi/runtime, ffsi/fluid, ffsi/shell,
# ffsi/coupler. The executables are compiled in a container of ffsi/build with the source tree
# and the host's CUDA toolkit ($FFSI_CUDA_HOME, default /usr/local/cuda) bind-mounted
# read-only, into build-docker/build (kept: rebuilds are incremental). Environment:
# FFSI_DOCKER_WORK (default build-docker/), OMP_NUM_THREADS (2), FFSI_RUN_ID (filament-docker),
# FFSI_DEBIAN_MIRROR, FFSI_DEBIAN_SECURITY (default: the host's security archive; none: the
# image has no security suite), FFSI_CUDA_HOME. Prints the time of each stage; docs/docker.md.
# Needs: docker (docker.io), docker-compose, and for the base image debootstrap and root.
# Exit status: 0 all three containers exited 0; 1 a stage failed; 2 bad arguments.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=${FFSI_DOCKER_WORK:-$ROOT/build-docker}
OUT=$WORK/run
transport=ipc images_only=0 rebuild=0 containers=1
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift ;;
    --transport) transport=$2; shift ;;
    --images-only) images_only=1 ;;
    --rebuild) rebuild=1 ;;
    --no-containers) containers=0 ;;
    -h|--help) awk 'NR > 1 && /^#/ {sub(/^# ?/, ""); print; next} NR > 1 {exit}' "$0"; exit 0 ;;
    *) echo "run_filament.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
case "$transport" in ipc|tcp) ;; *) echo "run_filament.sh: --transport ipc or tcp" >&2; exit 2 ;; esac
CUDA=${FFSI_CUDA_HOME:-/usr/local/cuda}
THREADS=${OMP_NUM_THREADS:-2}
RUN_ID=${FFSI_RUN_ID:-filament-docker}
JOBS=${FFSI_DOCKER_JOBS:-$(nproc)}
mkdir -p "$WORK"
TIMES=$WORK/times.txt
echo "# $(date -u +%FT%TZ) $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null) $(nproc) cores," \
  "load average $(cut -d' ' -f1-3 /proc/loadavg)" > "$TIMES"

say() { echo "run_filament.sh: $*" >&2; }
die() { say "$*"; exit 1; }
# stage NAME COMMAND...: runs COMMAND, records its wall time in $TIMES.
stage() {
  local name=$1 t0 t1
  shift
  t0=$(date +%s%N)
  "$@" || die "$name failed"
  t1=$(date +%s%N)
  local ds=$(( (t1 - t0) / 100000000 ))
  printf '%-10s %5d.%d s\n' "$name" $((ds / 10)) $((ds % 10)) | tee -a "$TIMES" >&2
}
have_image() { docker image inspect "$1" >/dev/null 2>&1; }

command -v docker >/dev/null || die "docker not found (apt-get install docker.io)"
docker info >/dev/null 2>&1 || die "no Docker engine answers (start dockerd)"

# The archive URIs of this host's apt sources, one a line: deb822 (URIs: in
# /etc/apt/sources.list.d/*.sources) and one-line ("deb [options] URI suite ..." in
# /etc/apt/sources.list and sources.list.d/*.list).
APT_SOURCES="/etc/apt/sources.list.d/*.sources, /etc/apt/sources.list(.d/*.list)"
apt_uris() {
  {
    grep -hs '^URIs:' /etc/apt/sources.list.d/*.sources | sed 's/^URIs:[[:space:]]*//' |
      tr ' \t' '\n\n'
    grep -hs '^deb[[:space:]]' /etc/apt/sources.list /etc/apt/sources.list.d/*.list |
      sed -E 's/^deb[[:space:]]+(\[[^]]*\][[:space:]]+)?//' | awk '{print $1}'
  } | grep -v '^$' || true
}
# The Debian archive for the base image: FFSI_DEBIAN_MIRROR, else the first non-security archive
# of this host's apt sources; none: says so and fails (no built-in fallback).
mirror() {
  [ -n "${FFSI_DEBIAN_MIRROR:-}" ] && { echo "$FFSI_DEBIAN_MIRROR"; return; }
  local m
  m=$(apt_uris | grep -v security | head -1 || true)
  if [ -z "$m" ]; then
    say "found no Debian archive in this host's apt sources ($APT_SOURCES):" \
      "set FFSI_DEBIAN_MIRROR to the archive to build the base image from"
    return 1
  fi
  echo "$m"
}
# The security archive: FFSI_DEBIAN_SECURITY, else the host's apt sources' one; empty: none.
security_mirror() {
  if [ -n "${FFSI_DEBIAN_SECURITY:-}" ]; then echo "$FFSI_DEBIAN_SECURITY"; return; fi
  apt_uris | grep security | head -1 || true
}

# ffsi/debian:12 from Debian's archive: debootstrap (minbase) into a directory, the suites
# bookworm, -updates and (where a security archive is known) -security in its sources, then
# docker import.
base_image() {
  [ "$(id -u)" -eq 0 ] || { say "the base image needs root (debootstrap)"; return 1; }
  command -v debootstrap >/dev/null || { say "apt-get install debootstrap"; return 1; }
  local m sec dir
  m=$(mirror) || return 1
  sec=$(security_mirror)
  [ -n "$sec" ] || say "found no security archive in this host's apt sources ($APT_SOURCES)" \
                       "and FFSI_DEBIAN_SECURITY is unset: the image's apt sources get no" \
                       "bookworm-security suite"
  dir=$(mktemp -d /tmp/ffsi-rootfs-XXXXXX)
  say "debootstrap bookworm from $m"
  debootstrap --variant=minbase bookworm "$dir" "$m" > "$WORK/debootstrap.log" 2>&1 ||
    { tail -5 "$WORK/debootstrap.log"; rm -rf "$dir"; return 1; }
  {
    echo "deb $m bookworm main"
    echo "deb $m bookworm-updates main"
    [ -z "$sec" ] || echo "deb $sec bookworm-security main"
  } > "$dir/etc/apt/sources.list"
  rm -rf "$dir"/var/cache/apt/archives/*.deb "$dir"/var/lib/apt/lists/*
  tar --numeric-owner -C "$dir" -c . | docker import -c 'CMD ["/bin/bash"]' - ffsi/debian:12 >/dev/null
  local rc=$?
  rm -rf "$dir"
  return $rc
}

# A Dockerfile without context (-): only apt-get, over the host's network (no bridge).
build_plain() { docker build --network host -t "$1" - < "$ROOT/docker/$2" > "$WORK/${1//\//_}.log" 2>&1 ||
                  { tail -20 "$WORK/${1//\//_}.log"; return 1; }; }
build_staged() { docker build --network host -t "$1" -f "$ROOT/docker/$2" "$WORK/stage" \
                   > "$WORK/${1//\//_}.log" 2>&1 || { tail -20 "$WORK/${1//\//_}.log"; return 1; }; }

# Compiles the four executables in a container: sources and CUDA read-only, no network.
compile() {
  local cuda_mount=() cuda_flag=-DFFSI_ENABLE_CUDA=OFF
  if [ -x "$CUDA/bin/nvcc" ]; then
    cuda_mount=(-v "$(readlink -f "$CUDA")":/usr/local/cuda:ro)
    cuda_flag=-DFFSI_ENABLE_CUDA=ON
  else
    say "no nvcc in $CUDA: building the fluid without the CUDA backend"
  fi
  mkdir -p "$WORK/build"
  docker run --rm --network none --user "$(id -u):$(id -g)" -e HOME=/tmp \
    -v "$ROOT":/src:ro "${cuda_mount[@]}" -v "$WORK/build":/build ffsi/build \
    sh -c "cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release $cuda_flag \
             -DBUILD_TESTING=OFF >/dev/null &&
           nice -n 10 cmake --build /build -j$JOBS --target ffsi-fluid ffsi-shell ffsi-coupler ffsi ffsi-keygen" \
    > "$WORK/compile.log" 2>&1 || { tail -20 "$WORK/compile.log"; return 1; }
}

stage_dir() {
  rm -rf "$WORK/stage"
  mkdir -p "$WORK/stage/bin"
  cp "$WORK"/build/bin/{ffsi-fluid,ffsi-shell,ffsi-coupler,ffsi,ffsi-keygen} "$WORK/stage/bin/"
  cp -r "$ROOT/cases" "$WORK/stage/cases"
}

# span FILE: seconds from the earliest start to the latest end (lines "NAME START END").
span() {
  local t
  t=$(awk '{print $2; print $3}' "$1" | xargs -n1 date +%s%N -d | sort -n | sed -n '1p;$p' |
      tr '\n' ' ')
  set -- $t
  local ds=$(( ($2 - $1) / 100000000 ))
  echo "$((ds / 10)).$((ds % 10))"
}
# Sum of the coupler's per-step wall times (coupling_steps.csv): the stepping alone.
steps_wall() { awk -F, 'NR > 1 {s += $4} END {printf "%.1f", s / 1e6}' "$1/coupling_steps.csv"; }

if [ $containers = 0 ]; then
  # The reference: the same executables and command lines, no containers.
  B=$WORK/build/bin
  [ -x "$B/ffsi-fluid" ] || die "no $B/ffsi-fluid: build the images first (--images-only)"
  rm -rf "$OUT"
  mkdir -p "$OUT/fluid" "$OUT/shell"
  OUT=$(cd "$OUT" && pwd)
  "$B/ffsi" run "$ROOT/cases/filament.case" --ci --print-commands --out "$OUT" > "$OUT/commands.txt" ||
    die "cannot resolve the case"
  export FFSI_RUN_ID=$RUN_ID FFSI_COUPLING_ENDPOINT=ipc://$OUT/coupler.sock \
    FFSI_CHECKPOINT_DIR=$OUT/checkpoint OMP_NUM_THREADS=$THREADS OMP_WAIT_POLICY=passive
  say "running the filament (--ci, ipc, OMP_NUM_THREADS=$THREADS) on the host in $OUT"
  C=$OUT/case.resolved.case
  declare -A pid t_start
  t_start[coupler]=$(date -u +%FT%T.%NZ)
  "$B/ffsi-coupler" "$C" --out "$OUT" --bind "$FFSI_COUPLING_ENDPOINT" > "$OUT/coupler.log" 2>&1 &
  pid[coupler]=$!
  t_start[fluid]=$(date -u +%FT%T.%NZ)
  "$B/ffsi-fluid" "$C" --out "$OUT/fluid" --backend cpu > "$OUT/fluid.log" 2>&1 &
  pid[fluid]=$!
  t_start[shell]=$(date -u +%FT%T.%NZ)
  "$B/ffsi-shell" "$C" --out "$OUT/shell" > "$OUT/shell.log" 2>&1 &
  pid[shell]=$!
  ok=0
  for s in coupler fluid shell; do
    rc=0
    wait "${pid[$s]}" || rc=$?
    echo "$s ${t_start[$s]} $(date -u +%FT%T.%NZ)" >> "$OUT/process_times.txt"
    echo "$s $rc" >> "$OUT/exit_status.txt"
    [ "$rc" = 0 ] || { ok=1; say "$s exited with status $rc: $(tail -1 "$OUT/$s.log")"; }
  done
  say "exit status: $(tr '\n' ' ' < "$OUT/exit_status.txt")"
  printf '%-10s %7s s\n' processes "$(span "$OUT/process_times.txt")" | tee -a "$TIMES" >&2
  printf '%-10s %7s s\n' steps "$(steps_wall "$OUT")" | tee -a "$TIMES" >&2
  exit $ok
fi

if [ $rebuild = 1 ] || ! have_image ffsi/debian:12; then stage base base_image; fi
if [ $rebuild = 1 ] || ! have_image ffsi/build; then stage build-env build_plain ffsi/build Dockerfile.build; fi
if [ $rebuild = 1 ] || ! have_image ffsi/runtime; then stage runtime build_plain ffsi/runtime Dockerfile.runtime; fi
[ $rebuild = 1 ] && rm -rf "$WORK/build"
stage compile compile
stage_dir
for x in fluid shell coupler; do stage "$x" build_staged "ffsi/$x" "Dockerfile.$x"; done
docker run --rm --network none ffsi/fluid --help | sed -n 2p >&2
[ $images_only = 1 ] && exit 0

# The run: the case resolved once (--ci) into the run directory, read by all three.
rm -rf "$OUT"
mkdir -p "$OUT/fluid" "$OUT/shell"
OUT=$(cd "$OUT" && pwd)
docker run --rm --network none --user "$(id -u):$(id -g)" -v "$OUT":/out --entrypoint ffsi \
  ffsi/coupler run /cases/filament.case --ci --print-commands --out /out > "$OUT/commands.txt" ||
  die "cannot resolve the case"
export FFSI_OUT=$OUT FFSI_RUN_ID=$RUN_ID FFSI_UID=$(id -u) FFSI_GID=$(id -g) OMP_NUM_THREADS=$THREADS
if [ "$transport" = tcp ]; then
  export FFSI_NETWORK=host FFSI_ENDPOINT=tcp://127.0.0.1:${FFSI_DOCKER_PORT:-5570}
else
  export FFSI_NETWORK=none FFSI_ENDPOINT=ipc:///out/coupler.sock
fi
project=ffsi$$
compose() { docker-compose -p "$project" -f "$ROOT/docker/compose.yaml" "$@"; }
run_case() {
  compose up -d --no-build >"$OUT/compose.log" 2>&1 || { cat "$OUT/compose.log"; return 1; }
  local ok=0 s id rc
  declare -A ids
  for s in coupler fluid shell; do ids[$s]=$(compose ps -q "$s"); done
  for s in coupler fluid shell; do
    id=${ids[$s]}
    rc=$(docker wait "$id")
    docker logs "$id" > "$OUT/$s.log" 2>&1
    echo "$s $rc" >> "$OUT/exit_status.txt"
    [ "$rc" = 0 ] || { ok=1; say "$s exited with status $rc: $(tail -1 "$OUT/$s.log")"; }
  done
  # Networks the containers had: none, or the host's (never a container bridge); when each
  # process ran (docker's own start and finish times).
  for s in coupler fluid shell; do
    id=${ids[$s]}
    echo "$s $(docker inspect -f '{{.HostConfig.NetworkMode}}' "$id")" >> "$OUT/network_mode.txt"
    echo "$s $(docker inspect -f '{{.State.StartedAt}} {{.State.FinishedAt}}' "$id")" \
      >> "$OUT/container_times.txt"
  done
  compose down >>"$OUT/compose.log" 2>&1
  return $ok
}
say "running the filament (--ci, $transport, OMP_NUM_THREADS=$THREADS) in $OUT"
stage run run_case
say "exit status: $(tr '\n' ' ' < "$OUT/exit_status.txt")"
# The run itself: first container start to last container exit (without compose's own work),
# and the stepping alone.
printf '%-10s %7s s\n' containers "$(span "$OUT/container_times.txt")" | tee -a "$TIMES" >&2
printf '%-10s %7s s\n' steps "$(steps_wall "$OUT")" | tee -a "$TIMES" >&2
say "series: $OUT/fluid/filament_series.csv; stage times: $TIMES"
