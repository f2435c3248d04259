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
target_link_libraries(ratsim_worlds PUBLIC ratsim::sim opencv_core PRIVATE ratsim::text opencv_imgproc opencv_imgcodecs)
ratsim_target_options(ratsim_worlds)

# The worlds depend on sim only. Their measurement programs (render rate, place recognition with
# the slam core) live in tools/measure.
