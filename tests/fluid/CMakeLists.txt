# Core tests build in the core-only mode too; the case-driven ones need the executable.
ffsi_add_gtest(test_fluid_taylor_green LABEL validation SOURCES test_taylor_green.cpp LIBS ffsi_fluid_core)
ffsi_add_gtest(test_fluid_operators LABEL unit SOURCES test_operators.cpp LIBS ffsi_fluid_core)
ffsi_add_gtest(test_fluid_normal_flux_switch LABEL unit SOURCES test_normal_flux_switch.cpp LIBS ffsi_fluid_core)
ffsi_add_gtest(test_fluid_repeated_step LABEL unit SOURCES test_repeated_step.cpp LIBS ffsi_fluid_core)
ffsi_add_gtest(test_fluid_open_boundaries LABEL validation SOURCES test_open_boundaries.cpp LIBS ffsi_fluid_core)
if(TARGET ffsi-fluid)
  ffsi_add_gtest(test_fluid_validation_cases LABEL validation SOURCES test_validation_cases.cpp LIBS ffsi_io)
  add_dependencies(test_fluid_validation_cases ffsi-fluid)
  ffsi_add_gtest(test_fluid_case_switches LABEL unit SOURCES test_case_switches.cpp LIBS ffsi_io)
  add_dependencies(test_fluid_case_switches ffsi-fluid)
  ffsi_add_gtest(test_fluid_open_boundary_input LABEL unit SOURCES test_open_boundary_input.cpp LIBS ffsi_fluid_app)
  ffsi_add_gtest(test_fluid_wall_stability LABEL validation SOURCES test_wall_stability.cpp)
  add_dependencies(test_fluid_wall_stability ffsi-fluid)
endif()
if(FFSI_HAVE_CUDA)
  # Skips without a GPU (counted as passed): run on a GPU machine with ctest -L gpu.
  ffsi_add_gtest(test_fluid_gpu LABEL gpu SOURCES test_taylor_green_gpu.cu LIBS ffsi_fluid_core)
  # The same comparison with the device's expf in place of __expf (a diagnostic of how much of
  # the CPU/CUDA difference the fast intrinsic makes).
  ffsi_add_gtest(test_fluid_gpu_precise_exp LABEL gpu SOURCES test_taylor_green_gpu.cu LIBS ffsi_fluid_core)
  target_compile_definitions(test_fluid_gpu_precise_exp PRIVATE FFSI_PRECISE_EXP)
  ffsi_add_gtest(test_fluid_open_boundaries_gpu LABEL gpu SOURCES test_open_boundaries_gpu.cu LIBS ffsi_fluid_core)
endif()
