# The render backends and the Simulation's parts are private to sim (sim/src): the tests that use
# them get that directory explicitly.
set(RATSIM_SIM_PRIVATE_INCLUDE ${PROJECT_SOURCE_DIR}/sim/src)
function(ratsim_sim_private_test name)
  ratsim_unit_test(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${RATSIM_SIM_PRIVATE_INCLUDE})
endfunction()

ratsim_unit_test(world_test SOURCES world_test.cpp LIBS ratsim_sim)
ratsim_sim_private_test(render_test SOURCES render_test.cpp LIBS ratsim_sim opencv_imgcodecs)
# EGL backend in a binary of its own: a process that loads libEGL cannot make OSMesa renderers
# (it re-runs itself as a child for the OSMesa reference images).
ratsim_sim_private_test(egl_renderer_test SOURCES egl_renderer_test.cpp LIBS ratsim_sim OWN_MAIN)
ratsim_sim_private_test(render_culling_test SOURCES render_culling_test.cpp LIBS ratsim_sim)
ratsim_unit_test(range_sensors_test SOURCES range_sensors_test.cpp LIBS ratsim_sim)
ratsim_unit_test(route_test SOURCES route_test.cpp LIBS ratsim_sim)
ratsim_unit_test(vehicles_test SOURCES vehicles_test.cpp LIBS ratsim_sim)
ratsim_unit_test(fisheye_test SOURCES fisheye_test.cpp LIBS ratsim_sim)
ratsim_unit_test(faults_test SOURCES faults_test.cpp LIBS ratsim_sim)
ratsim_unit_test(simulation_test SOURCES simulation_test.cpp LIBS ratsim_sim)
ratsim_unit_test(prefetch_source_test SOURCES prefetch_source_test.cpp LIBS ratsim_sim)
ratsim_unit_test(imu_test SOURCES imu_test.cpp LIBS ratsim_sim)
# The Simulation's parts, each on hand-made inputs.
ratsim_unit_test(events_test SOURCES events_test.cpp LIBS ratsim_sim)
ratsim_sim_private_test(scene_lighting_test SOURCES scene_lighting_test.cpp LIBS ratsim_sim)
ratsim_sim_private_test(link_faults_test SOURCES link_faults_test.cpp LIBS ratsim_sim)
ratsim_sim_private_test(imu_model_test SOURCES imu_model_test.cpp LIBS ratsim_sim)
ratsim_sim_private_test(sensor_suite_test SOURCES sensor_suite_test.cpp LIBS ratsim_sim)
ratsim_sim_private_test(camera_effects_test SOURCES camera_effects_test.cpp LIBS ratsim_sim)
# The test rewrites records itself (CRCs from zlib).
find_package(ZLIB REQUIRED)
ratsim_unit_test(frame_log_test SOURCES frame_log_test.cpp LIBS ratsim_sim ratsim_worlds ZLIB::ZLIB)
# Timed measurement of frame logs on rendered park and lab frames; not a test.
add_executable(frame_log_measure frame_log_measure.cpp)
target_link_libraries(frame_log_measure PRIVATE ratsim_sim ratsim_worlds ratsim_scenarios)
ratsim_target_options(frame_log_measure)
# The geometry module (sim/geometry_include/ratsim/geometry); the slam copy of the wrap beside it.
ratsim_unit_test(geometry_test SOURCES geometry/angles_test.cpp geometry/pose_test.cpp
                 LIBS ratsim::geometry ratsim::ratslam)
