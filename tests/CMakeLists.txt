add_subdirectory(text)
add_subdirectory(slam)
add_subdirectory(tools)
add_subdirectory(sim)
add_subdirectory(worlds)
add_subdirectory(scenarios)
add_subdirectory(browser)
add_subdirectory(rosbag)
add_subdirectory(mcap)
add_subdirectory(slurm)

# Under ThreadSanitizer (RATSIM_TSAN): the tests whose work runs on threads of ours, i.e. the
# simulation's render workers (render_threads defaults to 2), the local sweep and batch pools and
# prefetching.
ratsim_tsan_test(render_threads simulation_test "Simulation.*")
ratsim_tsan_test(sweep_jobs cli_test "Sweep.*:Batch.*")
# Prefetching: the simulation made, read and destroyed on a thread of its own beside SLAM's.
ratsim_tsan_test(prefetch_source prefetch_source_test "*")
ratsim_tsan_test(prefetch_run cli_test "Run.PrefetchingChangesNoOutputByte")
