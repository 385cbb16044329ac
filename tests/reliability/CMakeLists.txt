# Checkpoint/restart and fault injection with the real solvers on a tiny
# filament (data/tiny_filament.case; docs/reliability.md). Both need ffsi, ffsi-coupler,
# ffsi-fluid and ffsi-shell in bin/, h5py and numpy.
#  - restart: uninterrupted vs SIGKILL + `ffsi run --restart`, bit-identical (CPU); a one-ulp
#    control; malformed restart directories refused (~10 s).
#  - fault_trials: 3 SIGKILL trials per process at seeded random times (~50 s). The full 20 per
#    process: `tests/reliability/fault_trials.py build OUT --trials 20 --seed 20261212`.
add_test(NAME reliability.restart
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_restart.py ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/reliability/restart)
add_test(NAME reliability.fault_trials
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fault_trials.py ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/reliability/fault_trials --trials 3 --seed 20261212)
set_tests_properties(reliability.restart reliability.fault_trials PROPERTIES LABELS coupled
  TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=2" RUN_SERIAL TRUE)
# The same restart test on variants of the tiny case: with k-epsilon on (k and eps must travel
# in the fluid's checkpoint), and with open boundaries (the emitter's and the outflow's
# particles, the particle kinds and the id counter), and coupled implicitly (the accelerator's
# history from earlier steps must travel in the coupler's checkpoint).
foreach(v kepsilon open implicit)
  add_test(NAME reliability.restart_${v}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_restart.py ${CMAKE_BINARY_DIR}
                   ${CMAKE_BINARY_DIR}/reliability/restart_${v})
  set_tests_properties(reliability.restart_${v} PROPERTIES LABELS coupled TIMEOUT 300
    ENVIRONMENT "OMP_NUM_THREADS=2;FFSI_RESTART_CASE=${CMAKE_CURRENT_SOURCE_DIR}/data/tiny_filament_${v}.case"
    RUN_SERIAL TRUE)
endforeach()

# The checkpoint file format and series resume on their own (libffsi/io).
ffsi_add_gtest(test_checkpoint_io LABEL unit TIMEOUT 60 SOURCES test_checkpoint_io.cpp
               LIBS ffsi_io)

# A run stopped by a non-converging step resumes with other coupling.iterations settings
# (tolerance, max_iterations, on_non_convergence), bit-identical with its own (~15 s).
add_test(NAME reliability.restart_iterations
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_restart_iterations.py
                 ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/reliability/restart_iterations)
set_tests_properties(reliability.restart_iterations PROPERTIES LABELS coupled TIMEOUT 300
  ENVIRONMENT "OMP_NUM_THREADS=2" RUN_SERIAL TRUE)

# A finished run extended by a restart with a later end (max_steps 30 -> 60), bit-identical with
# the uninterrupted run (~10 s).
add_test(NAME reliability.restart_extend
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_restart_extend.py
                 ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/reliability/restart_extend)
set_tests_properties(reliability.restart_extend PROPERTIES LABELS coupled TIMEOUT 300
  ENVIRONMENT "OMP_NUM_THREADS=2" RUN_SERIAL TRUE)
