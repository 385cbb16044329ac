# Test suites, labelled for ctest: unit, validation, coupled, regression, gpu, docker.
# Each area owns a subfolder; ffsi_add_gtest() is the one way to add a suite.
# The OpenMP environment of every test (see ffsi_add_gtest); a GPU-machine build may pass
# -DFFSI_TEST_THREADS=16 to run tests one at a time with all cores.
set(FFSI_TEST_THREADS 1 CACHE STRING "OMP_NUM_THREADS for each ctest test")
set(FFSI_TEST_THREADS_ENV "OMP_NUM_THREADS=${FFSI_TEST_THREADS};OMP_WAIT_POLICY=passive")
function(ffsi_add_gtest name)
  cmake_parse_arguments(T "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  # PRE_TEST discovery: test binaries are not run at build time (they may need a GPU).
  # The environment is set through /usr/bin/env as the test "emulator": CMake 3.25's
  # gtest_discover_tests drops every ENVIRONMENT entry after the first (the list's ';' is lost
  # in the generated file), which silently left FFSI_BINARY_DIR and OMP_NUM_THREADS unset.
  # One OpenMP thread per test, sleeping waits: ctest runs nproc tests at once, and two
  # 2-thread tests on 2 cores made the barrier-heavy small cases (Poiseuille, Couette) 20-60x
  # slower on the CI machine than alone (a spinning thread waits on a descheduled one).
  set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR
    "/usr/bin/env;FFSI_SOURCE_DIR=${PROJECT_SOURCE_DIR};FFSI_BINARY_DIR=${CMAKE_BINARY_DIR};${FFSI_TEST_THREADS_ENV}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${T_LABEL}" TIMEOUT ${T_TIMEOUT})
endfunction()

# In core-only mode (GPU machine: no protobuf/HDF5/zmq) only the I/O-free areas are added;
# tests/fluid must then guard its I/O-dependent suites with if(NOT FFSI_CORE_ONLY).
if(FFSI_CORE_ONLY)
  set(FFSI_TEST_AREAS core turbulence fluid)
else()
  set(FFSI_TEST_AREAS core case io fluid turbulence shell coupling validation regression tools
      reliability)
endif()
foreach(area ${FFSI_TEST_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
# The CI-size filament in three containers against the same executables on the host
# (docker/run_filament.sh, docs/docker.md). Label docker only: `./run test` leaves it out (CI has
# no Docker engine); run it with `ctest -L docker`. Skipped (77) where no engine answers.
add_test(NAME docker.filament_ci
         COMMAND ${PROJECT_SOURCE_DIR}/tests/docker/test_filament_docker.sh ${CMAKE_BINARY_DIR})
set_tests_properties(docker.filament_ci PROPERTIES LABELS docker TIMEOUT 3600 SKIP_RETURN_CODE 77)
