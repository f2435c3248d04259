ratsim_unit_test(cli_test
                 SOURCES inputs_test.cpp run_folder_test.cpp replay_test.cpp map_plot_test.cpp
                         render_test.cpp run_test.cpp command_line_test.cpp dataset_export_test.cpp
                         dataset_import_test.cpp record_sweep_test.cpp image_header_test.cpp
                         rosbag_test.cpp
                         mcap_writer_test.cpp
                 LIBS ratsim_cli)
# The command-line tests run the real executable.
target_compile_definitions(cli_test PRIVATE RATSIM_EXE="$<TARGET_FILE:ratsim>")
add_dependencies(cli_test ratsim)
ratsim_unit_test(report_test SOURCES report_test.cpp LIBS ratsim_cli)
# The subcommand's exit codes are tested on the real executable.
target_compile_definitions(report_test PRIVATE RATSIM_EXE="$<TARGET_FILE:ratsim>")
add_dependencies(report_test ratsim)
ratsim_unit_test(fusion_recorder_test SOURCES fusion_recorder_test.cpp LIBS ratsim_cli)
ratsim_unit_test(png_file_test SOURCES png_file_test.cpp LIBS ratsim_tools_common)
ratsim_unit_test(reproduction_tables_test SOURCES reproduction_tables_test.cpp LIBS ratsim_cli)
# `ratsim reproduce` runs the real executable over a suite of 1-second lab scenarios.
ratsim_unit_test(reproduce_test SOURCES reproduce_test.cpp LIBS ratsim_cli)
target_compile_definitions(reproduce_test PRIVATE RATSIM_EXE="$<TARGET_FILE:ratsim>")
add_dependencies(reproduce_test ratsim)
