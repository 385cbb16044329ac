ffsi_add_gtest(test_io LABEL unit SOURCES test_particle_writer.cpp test_time_series.cpp test_json.cpp test_progress.cpp
               LIBS ffsi_io ${HDF5_C_LIBRARIES})
target_include_directories(test_io PRIVATE ${HDF5_INCLUDE_DIRS})
