# ratslam: the SLAM core. Depends on OpenCV core/imgproc and zlib (map-state CRCs) only: no
# simulator, no parser, nothing of ours (not even ratsim::geometry: its pi and angle wrap are
# copies in include/ratslam/angles.h, same value and convention).
add_library(ratslam
  src/experience_map.cpp
  src/fusion.cpp
  src/image.cpp
  src/params.cpp
  src/pipeline.cpp
  src/pose_cells.cpp
  src/sad.cpp
  src/seqslam.cpp
  src/serialization.cpp
  src/template_search.cpp
  src/view_templates.cpp
  src/visual_odometry.cpp
)
add_library(ratsim::ratslam ALIAS ratslam)
target_include_directories(ratslam PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(ZLIB REQUIRED)
target_link_libraries(ratslam PUBLIC opencv_core opencv_imgproc PRIVATE ZLIB::ZLIB)
ratsim_target_options(ratslam)

# ratslam_io: parameters as JSON (load, save, print) through the structs' single field list.
add_library(ratslam_io src/io/params_json.cpp)
add_library(ratsim::ratslam_io ALIAS ratslam_io)
target_link_libraries(ratslam_io PUBLIC ratslam nlohmann_json::nlohmann_json)
ratsim_target_options(ratslam_io)
