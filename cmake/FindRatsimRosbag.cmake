# ROS 1 bags (Debian's librosbag-storage-dev, pulled in by librosbag-dev) with the message headers of
# libsensor-msgs-dev, libnav-msgs-dev, libgeometry-msgs-dev and libtf2-msgs-dev. Optional: without
# them ratsim builds and `--format rosbag` / replay of a bag say so. Defines the target
# ratsim_rosbag (INTERFACE) and RATSIM_HAVE_ROSBAG (a cache entry, so tests/ sees it too).
# Debian's rosbag_storage.pc requires pluginlib.pc, which Debian does not ship, and its CMake
# config is catkin's: the headers and libraries are found one by one instead.
set(RATSIM_HAVE_ROSBAG OFF CACHE INTERNAL "ROS bag support")
if(NOT RATSIM_ROSBAG)
  message(STATUS "ROS bags: off (RATSIM_ROSBAG=OFF)")
  return()
endif()
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(ROSBAG_MSGS_INCLUDE_DIR sensor_msgs/Image.h PATHS ${ROSBAG_INCLUDE_DIR})
# rosbag/bag.h includes pluginlib, which includes class_loader, rcpputils, rcutils and
# ament_index_cpp: Debian installs each under /usr/include/<name>/<name>/.
set(_rosbag_dirs)
foreach(_header pluginlib/class_loader.hpp class_loader/class_loader.hpp rcpputils/shared_library.hpp
                rcutils/time.h ament_index_cpp/get_package_prefix.hpp)
  get_filename_component(_pkg ${_header} DIRECTORY)
  find_path(ROSBAG_${_pkg}_DIR ${_header} PATH_SUFFIXES ${_pkg})
  if(ROSBAG_${_pkg}_DIR)
    list(APPEND _rosbag_dirs ${ROSBAG_${_pkg}_DIR})
  endif()
endforeach()
set(_rosbag_libs)
foreach(_lib rosbag_storage rostime cpp_common roscpp_serialization console_bridge class_loader boost_filesystem)
  find_library(ROSBAG_LIB_${_lib} ${_lib})
  if(ROSBAG_LIB_${_lib})
    list(APPEND _rosbag_libs ${ROSBAG_LIB_${_lib}})
  else()
    set(_rosbag_missing ${_lib})
  endif()
endforeach()
list(LENGTH _rosbag_dirs _rosbag_ndirs)
if(ROSBAG_INCLUDE_DIR AND ROSBAG_MSGS_INCLUDE_DIR AND _rosbag_ndirs EQUAL 5 AND NOT _rosbag_missing)
  set(RATSIM_HAVE_ROSBAG ON CACHE INTERNAL "ROS bag support")
  add_library(ratsim_rosbag INTERFACE)
  target_include_directories(ratsim_rosbag SYSTEM INTERFACE ${ROSBAG_INCLUDE_DIR} ${_rosbag_dirs})
  target_link_libraries(ratsim_rosbag INTERFACE ${_rosbag_libs})
  message(STATUS "ROS bags: ${ROSBAG_LIB_rosbag_storage}")
else()
  message(STATUS "ROS bags: not found (install librosbag-dev and the message -dev packages); "
                 "ratsim builds without the rosbag format")
endif()
