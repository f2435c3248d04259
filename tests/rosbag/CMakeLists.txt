# A bag written by hand with Debian's python3-rosbag (write_bag.py), not by ratsim, replayed with
# its topics (label interop): ratsim reads bags it did not write.
if(NOT RATSIM_HAVE_ROSBAG)
  return()  # built without librosbag-dev (setup.sh installs it)
endif()
add_test(NAME interop.rosbag_python
         COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim> -DPYTHON=/usr/bin/python3
                 -DWRITER=${CMAKE_CURRENT_SOURCE_DIR}/write_bag.py
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/python_bag
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_python_bag.cmake)
set_tests_properties(interop.rosbag_python PROPERTIES LABELS interop TIMEOUT 300)
