# Google Benchmark programs for the slam core. Not part of the default test run: built when
# RATSIM_BUILD_BENCHMARKS is ON, run with `cmake --build <dir> --target bench`, and registered
# with ctest under the label `benchmark` only (ctest -L benchmark), so `ctest -L unit` skips it.
add_executable(ratsim_bench
  bench_view_templates.cpp
  bench_pose_cells.cpp
  bench_experience_map.cpp
  bench_pipeline.cpp
  bench_visual_odometry.cpp
  bench_fusion.cpp
  bench_prepare.cpp
  bench_core.cpp
  bench_template_search.cpp
)
target_link_libraries(ratsim_bench PRIVATE ratsim::ratslam benchmark::benchmark
                                           benchmark::benchmark_main)
ratsim_target_options(ratsim_bench)
set_target_properties(ratsim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Full run with the library's defaults; pass filters by running the program directly.
add_custom_target(bench
  COMMAND ratsim_bench
  DEPENDS ratsim_bench
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
  USES_TERMINAL
  COMMENT "Running ratsim_bench")

# Smoke run for ctest: every benchmark once, briefly. Label `benchmark` only.
enable_testing()
add_test(NAME ratsim_bench COMMAND ratsim_bench --benchmark_min_time=0.01)
set_tests_properties(ratsim_bench PROPERTIES LABELS benchmark)

# Simulation throughput per world (physics, rendering, rays). Separate program: it needs the
# simulator and the worlds, the slam benchmarks do not. It links only what it times: sim, the
# worlds, and scenarios for DefaultWorldSetup (the world and sensors a scenario run uses).
add_executable(ratsim_sim_bench bench_sim.cpp)
target_link_libraries(ratsim_sim_bench PRIVATE ratsim::sim ratsim::worlds ratsim::scenarios
                                               benchmark::benchmark benchmark::benchmark_main)
ratsim_target_options(ratsim_sim_bench)
set_target_properties(ratsim_sim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_test(NAME ratsim_sim_bench COMMAND ratsim_sim_bench --benchmark_min_time=0.01)
set_tests_properties(ratsim_sim_bench PROPERTIES LABELS benchmark ENVIRONMENT RATSIM_BENCH_FRAMES=1)

# Soak: 20 minutes of simulated lab driving (~12,000 frames) with profile.csv, so resident memory
# and per-frame time can be read against the map's growth (docs/reliability.md, "Soak"). The
# figure is the run folder's plots/profile.png.
add_test(NAME soak.lab_20min
         COMMAND ratsim run --world lab --duration 1200 --profile --quiet --out ${CMAKE_BINARY_DIR}/soak/lab_20min)
set_tests_properties(soak.lab_20min PROPERTIES LABELS benchmark TIMEOUT 3600)
