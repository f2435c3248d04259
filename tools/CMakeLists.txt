# The command line in layers, each a library so tests drive them without a process:
#   ratsim_tools_common  errors, run folders (atomic, marked), progress bars, image headers,
#                        PNG files
#   ratsim_report        run and sweep folders read back (run_data, trials), the chart kit (chart),
#                        one file per figure (report/figures/), and report.html
#   ratsim_datasets      dataset formats: TUM RGB-D, EuRoC, KITTI, folders, ROS bags (write and
#                        read), MCAP (write), image sequences and trajectories
#   ratsim_cli           the subcommands' jobs: replay, run (over scenarios::RunScenario),
#                        record, sweep, export, batch, reproduce, render
# and `ratsim` (main.cpp), which parses arguments and calls them.
add_library(ratsim_tools_common
  common/image_header.cpp
  common/png_file.cpp
  common/progress.cpp
  common/run_folder.cpp
)
target_include_directories(ratsim_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ratsim_tools_common PUBLIC ratsim::text opencv_core opencv_imgcodecs opencv_videoio fmt::fmt
                                                 nlohmann_json::nlohmann_json)
ratsim_target_options(ratsim_tools_common)

add_library(ratsim_report
  report/chart.cpp
  report/csv_table.cpp
  report/map_plot.cpp
  report/plots.cpp
  report/report.cpp
  report/run_data.cpp
  report/trials.cpp
  report/figures/class_map.cpp
  report/figures/figure_parts.cpp
  report/figures/fusion_super_templates.cpp
  report/figures/fusion_weights.cpp
  report/figures/profile.cpp
  report/figures/recall_error.cpp
  report/figures/sweep.cpp
  report/figures/templates.cpp
  report/figures/trajectory.cpp
)
target_link_libraries(ratsim_report PUBLIC ratsim_tools_common ratslam ratsim::scenarios opencv_imgproc)
ratsim_target_options(ratsim_report)

# MCAP chunks are zstd-compressed and CRC32-checked: Debian's libzstd-dev and zlib1g-dev.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)

add_library(ratsim_datasets
  datasets/dataset_export.cpp
  datasets/dataset_import.cpp
  datasets/rosbag_export.cpp
  datasets/rosbag_import.cpp
  datasets/mcap_streams.cpp
  datasets/mcap_writer.cpp
  datasets/sequence.cpp
)
target_link_libraries(ratsim_datasets PUBLIC ratsim_tools_common ratslam ratsim::sim ratsim::scenarios opencv_imgproc
                                      PkgConfig::ZSTD ZLIB::ZLIB)
ratsim_target_options(ratsim_datasets)
# ROS bags are optional: without librosbag-dev the rosbag files compile to a clear error.
include(FindRatsimRosbag)
if(RATSIM_HAVE_ROSBAG)
  target_link_libraries(ratsim_datasets PRIVATE ratsim_rosbag)
  set_source_files_properties(datasets/rosbag_export.cpp datasets/rosbag_import.cpp
                              PROPERTIES COMPILE_DEFINITIONS RATSIM_HAVE_ROSBAG=1)
endif()

add_library(ratsim_cli
  cli/batch.cpp
  cli/export.cpp
  cli/fusion_recorder.cpp
  cli/jobs.cpp
  cli/mcap_recorder.cpp
  cli/place_recorder.cpp
  cli/record.cpp
  cli/render.cpp
  cli/replay.cpp
  cli/reproduce.cpp
  cli/reproduction_tables.cpp
  cli/run.cpp
  cli/run_recorder.cpp
  cli/sweep.cpp
)
target_link_libraries(ratsim_cli PUBLIC ratsim_tools_common ratsim_report ratsim_datasets ratslam ratslam_io
                                        ratsim::sim ratsim::worlds ratsim::scenarios PRIVATE yaml-cpp)
ratsim_target_options(ratsim_cli)

add_subdirectory(sample)
add_subdirectory(measure)

add_executable(ratsim main.cpp)
target_link_libraries(ratsim PRIVATE ratsim_cli ratsim_sample CLI11::CLI11)
ratsim_target_options(ratsim)
