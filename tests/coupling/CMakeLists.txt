# Coupled tests: real processes over real sockets. The stand-in participants land in bin/ so
# that `ffsi run` can start them (FFSI_FLUID_EXE / FFSI_SHELL_EXE).
add_executable(ffsi-standin-fluid standins/fake_fluid.cpp)
target_link_libraries(ffsi-standin-fluid PRIVATE ffsi_participant ffsi_case)
add_executable(ffsi-standin-structure standins/fake_structure.cpp)
target_link_libraries(ffsi-standin-structure PRIVATE ffsi_participant ffsi_case)

ffsi_add_gtest(test_coupling_messages LABEL unit SOURCES test_messages.cpp LIBS ffsi_participant)
# The interface accelerators on a linear interface map with a known fixed point.
ffsi_add_gtest(test_coupling_acceleration LABEL unit SOURCES test_acceleration.cpp
               LIBS ffsi_participant)
ffsi_add_gtest(test_coupling_processes LABEL coupled TIMEOUT 120 SOURCES test_processes.cpp
               LIBS ffsi_participant)
add_dependencies(test_coupling_processes ffsi-coupler ffsi-run ffsi-standin-fluid ffsi-standin-structure
                 ffsi_proto_python)
# Where the executables and case files are (the ENVIRONMENT list of ffsi_add_gtest does not
# reach the test reliably, so bake the paths in).
target_compile_definitions(test_coupling_processes PRIVATE
  FFSI_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  FFSI_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The Python beam (tools/python_beam/), alone (unit) and coupled (coupled).
set(FFSI_PYBEAM ${PROJECT_SOURCE_DIR}/tools/python_beam)
foreach(t static frequency coupled protocol curve implicit)
  if(t STREQUAL "static" OR t STREQUAL "frequency")
    set(lbl unit)
  else()
    set(lbl coupled)
  endif()
  add_test(NAME python_beam.${t} COMMAND /usr/bin/python3 ${FFSI_PYBEAM}/test_beam_${t}.py)
  set_tests_properties(python_beam.${t} PROPERTIES LABELS ${lbl} TIMEOUT 60
    ENVIRONMENT "FFSI_BINARY_DIR=${CMAKE_BINARY_DIR};FFSI_PROTO_PYTHON=${CMAKE_BINARY_DIR}/python")
endforeach()
# The kinematic filament (a prescribed flapping motion as the STRUCTURE) with the stand-in fluid.
add_test(NAME python_beam.kinematic COMMAND /usr/bin/python3 ${FFSI_PYBEAM}/test_kinematic_coupled.py)
set_tests_properties(python_beam.kinematic PROPERTIES LABELS coupled TIMEOUT 60
  ENVIRONMENT "FFSI_BINARY_DIR=${CMAKE_BINARY_DIR};FFSI_PROTO_PYTHON=${CMAKE_BINARY_DIR}/python")
# The beam coupled implicitly, with the stand-in and the real fluid (filament_light
# included; ~25-40 s: eight runs, five of them with ffsi-fluid), and refused without the capability.
set_tests_properties(python_beam.implicit PROPERTIES TIMEOUT 300)

# The real solvers coupled (tiny filament, ~2 s): interface momentum balance of the
# pairwise load, ipc:// vs tcp:// bit-identical, Eq. 28 = lambda L/dx x pairwise.
add_test(NAME coupling.real_solvers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_real_coupled.py ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/coupling/real_solvers)
set_tests_properties(coupling.real_solvers PROPERTIES LABELS coupled TIMEOUT 120)

# The explicit scheme's limit: cases/validation/filament_light.case without its
# coupling.iterations block stops with the fluid's named error (~10 s); the implicit run is
# validation.filament_light.
add_test(NAME coupling.light_structure_explicit_fails
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_light_structure.py
                 ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/coupling/light_structure)
set_tests_properties(coupling.light_structure_explicit_fails PROPERTIES LABELS coupled
  TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1")

# CURVE on the coupling sockets (docs/security.md).
ffsi_add_gtest(test_coupling_security LABEL coupled TIMEOUT 120 SOURCES test_security.cpp
               LIBS ffsi_participant)
add_dependencies(test_coupling_security ffsi-coupler ffsi-run ffsi-keygen ffsi-standin-fluid
                 ffsi-standin-structure)
target_compile_definitions(test_coupling_security PRIVATE
  FFSI_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  FFSI_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# libFuzzer targets for message decoding/checks and case-file loading
# (tests/fuzz, built with clang by run_fuzz.sh the first time; skipped without clang). Bounded:
# 25 s of fuzzing each; any crash, sanitizer report, hang or > 512 MB allocation fails.
foreach(t messages case)
  add_test(NAME fuzz.${t}
           COMMAND ${PROJECT_SOURCE_DIR}/tests/fuzz/run_fuzz.sh ${t} ${CMAKE_BINARY_DIR} 25)
  set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()

# Coupler, fluid and structure in three network namespaces over tcp + CURVE,
# with 1 ms of added latency per link; byte-identical to the single-host run (tests/netns).
add_test(NAME netns.three_hosts COMMAND ${PROJECT_SOURCE_DIR}/tests/netns/run_netns.sh
         ${CMAKE_BINARY_DIR})
set_tests_properties(netns.three_hosts PROPERTIES LABELS coupled TIMEOUT 120 SKIP_RETURN_CODE 77)
