# Timed measurements of the generated worlds (not tests): render rate, and place recognition
# along each world's route with the slam core's template matcher. Here rather than in worlds/,
# so the worlds depend on sim only.
add_executable(outdoor_world_measure outdoor_world_measure.cpp)
target_link_libraries(outdoor_world_measure PRIVATE ratsim::worlds ratsim::ratslam opencv_imgcodecs)
ratsim_target_options(outdoor_world_measure)

add_executable(indoor_world_measure indoor_world_measure.cpp)
target_link_libraries(indoor_world_measure PRIVATE ratsim::worlds ratsim::ratslam opencv_imgcodecs)
ratsim_target_options(indoor_world_measure)

# docs/camera_effects.md's pictures (docs/images/camera_effects_*) and its exposure-lag table.
add_executable(camera_effects_pictures camera_effects_pictures.cpp)
target_link_libraries(camera_effects_pictures PRIVATE ratsim::scenarios ratsim::worlds ratsim::sim opencv_imgcodecs)
ratsim_target_options(camera_effects_pictures)
