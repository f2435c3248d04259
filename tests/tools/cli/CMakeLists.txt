add_executable(cli_test inputs_test.cpp run_folder_test.cpp replay_test.cpp map_plot_test.cpp render_test.cpp run_test.cpp
                        command_line_test.cpp)
target_link_libraries(cli_test PRIVATE ratsim_cli GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE RATSIM_EXE="$<TARGET_FILE:ratsim>")
add_dependencies(cli_test ratsim)
ratsim_target_options(cli_test)
gtest_discover_tests(cli_test PROPERTIES LABELS unit)
