# ratsim_cli: the command line's jobs (replay, inputs, run folders, plots) as a library, so tests
# can drive them without a process.
add_library(ratsim_cli
  cli/batch.cpp
  cli/dataset_export.cpp
  cli/export.cpp
  cli/fusion_recorder.cpp
  cli/dataset_import.cpp
  cli/jobs.cpp
  cli/map_plot.cpp
  cli/plots.cpp
  cli/place_recorder.cpp
  cli/progress.cpp
  cli/record.cpp
  cli/report.cpp
  cli/render.cpp
  cli/replay.cpp
  cli/run.cpp
  cli/run_folder.cpp
  cli/run_recorder.cpp
  cli/image_header.cpp
  cli/sequence.cpp
  cli/sweep.cpp
)
target_include_directories(ratsim_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ratsim_cli PUBLIC ratslam ratslam_io ratsim::sim ratsim::worlds ratsim::scenarios opencv_imgcodecs opencv_videoio
                                        fmt::fmt nlohmann_json::nlohmann_json PRIVATE yaml-cpp)
ratsim_target_options(ratsim_cli)

add_subdirectory(sample)

add_executable(ratsim main.cpp)
target_link_libraries(ratsim PRIVATE ratsim_cli ratsim_sample CLI11::CLI11)
ratsim_target_options(ratsim)
