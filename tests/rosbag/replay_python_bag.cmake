# write_bag.py's bag replayed with its topics: one frame per image message, the ground truth of
# /gt on every frame, the odometry of /odom driving every frame.
#   cmake -DRATSIM=exe -DPYTHON=/usr/bin/python3 -DWRITER=write_bag.py -DOUT=dir -P replay_python_bag.cmake
set(frames 60)
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${PYTHON} ${WRITER} ${OUT}/hand.bag --frames ${frames} --lap 30 RESULT_VARIABLE rc
                ERROR_VARIABLE e)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "write_bag.py failed (${rc}): ${e}")
endif()
execute_process(COMMAND ${RATSIM} replay ${OUT}/hand.bag --image-topic /camera/image_raw/compressed
                        --odometry-topic /odom --groundtruth-topic /gt --quiet --out ${OUT}/run
                RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
message("${o}${e}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ratsim replay of the python bag exited with ${rc}")
endif()

# frames.csv: a header and one row per image message, each driven by the external odometry.
file(STRINGS ${OUT}/run/frames.csv rows)
list(LENGTH rows n)
math(EXPR n "${n} - 1")
if(NOT n EQUAL frames)
  message(FATAL_ERROR "frames.csv has ${n} frames, the bag ${frames} images")
endif()
list(GET rows 0 header)
string(REPLACE "," ";" header "${header}")
list(FIND header external_odometry column)
if(column LESS 0)
  message(FATAL_ERROR "frames.csv has no external_odometry column")
endif()
list(REMOVE_AT rows 0)
foreach(row ${rows})
  string(REPLACE "," ";" fields "${row}")
  list(GET fields ${column} external)
  if(NOT external MATCHES "^(1|true)$")
    message(FATAL_ERROR "a frame ran without the bag's odometry: ${row}")
  endif()
endforeach()

# Ground truth on every frame, from the bag's /gt topic.
file(STRINGS ${OUT}/run/groundtruth.txt truth REGEX "^[0-9]")
list(LENGTH truth n)
if(NOT n EQUAL frames)
  message(FATAL_ERROR "groundtruth.txt has ${n} poses, expected ${frames}")
endif()
file(READ ${OUT}/run/summary.json summary)
string(JSON format GET "${summary}" input_format)
string(JSON truth_source GET "${summary}" groundtruth)
if(NOT format STREQUAL "rosbag" OR NOT truth_source MATCHES "hand.bag:/gt$")
  message(FATAL_ERROR "summary.json: input_format ${format}, groundtruth ${truth_source}")
endif()
message("python bag: ${frames} frames with /odom odometry and /gt ground truth")
