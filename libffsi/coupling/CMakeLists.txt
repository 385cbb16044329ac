# ffsi_participant: the coupling participant library (ZeroMQ + protobuf), linked by both solvers,
# the stand-ins and the coupler (which uses only its message helpers, never the reverse).
add_library(ffsi_participant src/messages.cpp src/config.cpp src/participant.cpp
            src/security.cpp src/acceleration.cpp)
target_include_directories(ffsi_participant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffsi_participant PUBLIC ffsi_proto cppzmq)
find_package(Threads REQUIRED)
target_link_libraries(ffsi_participant PUBLIC Threads::Threads)
target_compile_features(ffsi_participant PUBLIC cxx_std_17)
