ffsi_add_gtest(test_k_epsilon LABEL unit SOURCES test_k_epsilon.cpp LIBS ffsi_core)
target_include_directories(test_k_epsilon PRIVATE ${PROJECT_SOURCE_DIR}/fluid_solver/core/include)
ffsi_add_gtest(test_k_epsilon_solver LABEL unit SOURCES test_k_epsilon_solver.cpp LIBS ffsi_fluid_core)
if(FFSI_HAVE_CUDA)
  # Skips without a GPU (counted as passed): run on a GPU machine with ctest -L gpu.
  ffsi_add_gtest(test_k_epsilon_gpu LABEL gpu SOURCES test_k_epsilon_gpu.cu LIBS ffsi_fluid_core)
endif()
