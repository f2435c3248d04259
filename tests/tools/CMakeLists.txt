ratsim_unit_test(sample_sequence_test SOURCES sample_sequence_test.cpp
                 LIBS ratsim_sample ratsim::geometry ratsim::ratslam ratsim::ratslam_io opencv_imgproc opencv_imgcodecs)
add_subdirectory(cli)
