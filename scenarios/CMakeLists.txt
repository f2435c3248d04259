# scenarios: declarative scenario files (world, vehicle, route, sensors, events, slam settings,
# evaluation and pass bounds) mapped onto the simulator's configuration, and the evaluation of
# SLAM runs against ground truth. Evaluation works on plain per-frame records, so recorded and
# simulated runs are scored alike.
add_library(ratsim_scenarios
  src/evaluation.cpp
  src/fusion_score.cpp
  src/ratslam_system.cpp
  src/runner.cpp
  src/scenario.cpp
  src/scenario_source.cpp
  src/system.cpp
  src/world_setup.cpp
)
add_library(ratsim::scenarios ALIAS ratsim_scenarios)
target_include_directories(ratsim_scenarios PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(ratsim_scenarios PUBLIC ratsim::ratslam ratslam_io ratsim::sim ratsim::worlds
                                              nlohmann_json::nlohmann_json fmt::fmt
                                       PRIVATE ratsim::text yaml-cpp)
ratsim_target_options(ratsim_scenarios)
