# Three-container coupled run on one host: coupler, fluid and shell, each in its own container.
# No container network: by default the containers have none at all (network_mode: none) and
# talk over a unix socket in the run directory, which all three mount at /out; with
# FFSI_NETWORK=host and FFSI_ENDPOINT=tcp://127.0.0.1:PORT they use the host's loopback instead
# (no CURVE keys needed on loopback: docs/security.md). docker/run_filament.sh builds the
# images, writes the resolved case into the run directory and sets the variables:
#   FFSI_OUT       the run directory on the host (required), mounted at /out
#   FFSI_CASE      the case as the containers see it (default /out/case.resolved.case)
#   FFSI_RUN_ID    the run id, the same for all three (default filament-docker)
#   FFSI_UID/GID   the user the processes run as (so that the files in FFSI_OUT are yours)
#   OMP_NUM_THREADS  OpenMP threads of each solver (default 2)
# By hand: FFSI_OUT=$PWD/out FFSI_UID=$(id -u) FFSI_GID=$(id -g) docker-compose -f docker/compose.yaml up
# (after `docker run --rm -v $PWD/out:/out ffsi/coupler ...`, see docs/docker.md).
version: "2.4"
x-common: &common
  environment:
    FFSI_RUN_ID: ${FFSI_RUN_ID:-filament-docker}
    FFSI_COUPLING_ENDPOINT: ${FFSI_ENDPOINT:-ipc:///out/coupler.sock}
    FFSI_CHECKPOINT_DIR: /out/checkpoint
    OMP_NUM_THREADS: ${OMP_NUM_THREADS:-2}
    OMP_WAIT_POLICY: passive
  network_mode: ${FFSI_NETWORK:-none}
  user: "${FFSI_UID:-0}:${FFSI_GID:-0}"
  volumes: ["${FFSI_OUT:?set FFSI_OUT to the run directory}:/out"]
services:
  coupler:
    <<: *common
    image: ffsi/coupler
    command: ["${FFSI_CASE:-/out/case.resolved.case}", "--out", "/out",
              "--bind", "${FFSI_ENDPOINT:-ipc:///out/coupler.sock}"]
  fluid:
    <<: *common
    image: ffsi/fluid
    command: ["${FFSI_CASE:-/out/case.resolved.case}", "--out", "/out/fluid", "--backend", "cpu"]
  shell:
    <<: *common
    image: ffsi/shell
    command: ["${FFSI_CASE:-/out/case.resolved.case}", "--out", "/out/shell"]
