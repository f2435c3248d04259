# ratsim_sample: the built-in synthetic image sequence (ray cast, no simulator) for `ratsim replay`.
add_library(ratsim_sample sample_sequence.cpp)
add_library(ratsim::sample ALIAS ratsim_sample)
target_include_directories(ratsim_sample PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_link_libraries(ratsim_sample PUBLIC opencv_core PRIVATE ratsim::geometry ratsim::ratslam ratsim_tools_common
                                                              opencv_imgproc opencv_imgcodecs fmt::fmt)
find_package(Threads REQUIRED)
target_link_libraries(ratsim_sample PRIVATE Threads::Threads)
ratsim_target_options(ratsim_sample)
