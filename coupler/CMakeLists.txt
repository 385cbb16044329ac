# ffsi-coupler: owns time and stage order of a coupled run (docs/protocol.md).
add_executable(ffsi-coupler main.cpp coupler.cpp coupler_run.cpp coupler_restart.cpp admission.cpp
               coupling_scheme.cpp implicit_scheme.cpp convergence.cpp checkpoint_policy.cpp
               step_log.cpp interface_vector.cpp)
target_link_libraries(ffsi-coupler PRIVATE ffsi_participant ffsi_case ffsi_io)
# `ffsi run` as its own executable until tools/ffsi's driver dispatches to ffsi_run_main.
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/ffsi/run_command.cpp)
add_executable(ffsi-run run_main.cpp ${PROJECT_SOURCE_DIR}/tools/ffsi/run_command.cpp
               ${PROJECT_SOURCE_DIR}/tools/ffsi/launch_plan.cpp)
target_include_directories(ffsi-run PRIVATE ${PROJECT_SOURCE_DIR}/tools/ffsi)
target_link_libraries(ffsi-run PRIVATE ffsi_participant ffsi_case ffsi_io)
target_compile_definitions(ffsi-run PRIVATE FFSI_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
endif()
# ffsi-keygen (tools/keys): CURVE key pairs for the coupling sockets (docs/security.md).
add_executable(ffsi-keygen ${PROJECT_SOURCE_DIR}/tools/keys/keygen.cpp)
target_link_libraries(ffsi-keygen PRIVATE ffsi_participant)
