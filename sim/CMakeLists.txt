# geometry: the one geometry module (frame-named poses, rotations, the angle wrap, pi, planar
# fits) on Eigen, at the bottom of the graph: sim, worlds, scenarios, tools, tests and bench use it.
# Its own include root so linking it exposes nothing of sim.
add_library(ratsim_geometry src/geometry/planar_fit.cpp)
add_library(ratsim::geometry ALIAS ratsim_geometry)
target_include_directories(ratsim_geometry PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/geometry_include>)
target_link_libraries(ratsim_geometry PUBLIC Eigen3::Eigen)
ratsim_target_options(ratsim_geometry)

# sim: MuJoCo worlds, off-screen rendering (OSMesa or EGL), ray-cast sensors, vehicles, faults.
add_library(ratsim_sim
  src/world.cpp
  src/route.cpp
  src/vehicles.cpp
  src/controllers.cpp
  src/depth_picture.cpp
  src/frustum_cull.cpp
  src/gl_scene.cpp
  src/lights.cpp
  src/osmesa_renderer.cpp
  src/egl_renderer.cpp
  src/range_sensors.cpp
  src/renderer.cpp
  src/fisheye.cpp
  src/faults.cpp
  src/camera_effects.cpp
  src/render_worker.cpp
  src/events.cpp
  src/scene_lighting.cpp
  src/link_faults.cpp
  src/imu_model.cpp
  src/sensor_suite.cpp
  src/simulation.cpp
  src/frame_log.cpp
  src/prefetch_source.cpp
  src/sensor_frame.cpp
)
add_library(ratsim::sim ALIAS ratsim_sim)
target_include_directories(ratsim_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(ratsim_sim PUBLIC mujoco::mujoco ratsim::geometry PRIVATE PkgConfig::OSMESA)
# EGL: headers only (libegl-dev). libEGL is never linked, only loaded at run time by the EGL
# backend: in a process that has it, MuJoCo cannot load GL for OSMesa contexts.
find_path(RATSIM_EGL_INCLUDE_DIR EGL/egl.h REQUIRED)
target_include_directories(ratsim_sim PRIVATE ${RATSIM_EGL_INCLUDE_DIR})
target_link_libraries(ratsim_sim PRIVATE ${CMAKE_DL_LIBS})
# Renderer frames are cv::Mat; the depth picture uses imgproc's colour maps.
target_link_libraries(ratsim_sim PUBLIC opencv_core opencv_imgproc)
# Frame logs: zlib for CRCs and compressed depth, PNG (imgcodecs) for colour images.
find_package(ZLIB REQUIRED)
target_link_libraries(ratsim_sim PRIVATE ZLIB::ZLIB opencv_imgcodecs)
ratsim_target_options(ratsim_sim)
