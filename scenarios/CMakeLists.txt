# scenarios: evaluation of SLAM runs against ground truth. Inputs are plain per-frame records, so
# the same code scores simulated and recorded runs; no simulator dependency.
add_library(ratsim_scenarios
  src/geometry.cpp
  src/evaluation.cpp
)
add_library(ratsim::scenarios ALIAS ratsim_scenarios)
target_include_directories(ratsim_scenarios PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(ratsim_scenarios PUBLIC ratsim::ratslam nlohmann_json::nlohmann_json)
ratsim_target_options(ratsim_scenarios)
