# worlds: generated simulation worlds (outdoor: park, suburb; indoor: lab, campus) and a catalog
# that names them, builds their MJCF from a seed, finishes them after loading and gives routes.
add_library(ratsim_worlds
  src/world_catalog.cpp
  # outdoor
  src/outdoor_assets.cpp
  src/outdoor_scenery.cpp
  src/park.cpp
  src/suburb.cpp
  # indoor
  src/indoor_mesh.cpp
  src/lab.cpp
  src/campus.cpp
)
add_library(ratsim::worlds ALIAS ratsim_worlds)
target_include_directories(ratsim_worlds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ratsim_worlds PUBLIC ratsim::sim opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)
ratsim_target_options(ratsim_worlds)

# Timed measurement of the outdoor worlds (render rate, place recognition); not a test.
add_executable(outdoor_world_measure src/outdoor_measure.cpp)
target_link_libraries(outdoor_world_measure PRIVATE ratsim_worlds ratsim::ratslam opencv_imgcodecs)
ratsim_target_options(outdoor_world_measure)

# Timed measurement of the indoor worlds (renders, render rate, place recognition); not a test.
add_executable(indoor_world_measure src/indoor_measure_main.cpp)
target_link_libraries(indoor_world_measure PRIVATE ratsim_worlds ratsim::ratslam opencv_imgcodecs)
ratsim_target_options(indoor_world_measure)
