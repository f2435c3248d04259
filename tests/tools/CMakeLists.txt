add_executable(sample_sequence_test sample_sequence_test.cpp)
target_link_libraries(sample_sequence_test PRIVATE ratsim_sample ratsim::ratslam ratsim::ratslam_io
                                                   opencv_imgproc opencv_imgcodecs GTest::gtest_main)
ratsim_target_options(sample_sequence_test)

gtest_discover_tests(sample_sequence_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
add_subdirectory(cli)
