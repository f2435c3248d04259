# Export -> replay gives the live run's results byte for byte, in every format.
#   cmake -DRATSIM=exe -DSCENARIO=file.yaml -DOUT=dir -DFORMAT=live -P round_trip.cmake
#   cmake -DRATSIM=exe -DSCENARIO=file.yaml -DOUT=dir -DFORMAT=tum|euroc|kitti|folder|rosbag -P round_trip.cmake
# FORMAT=live runs the scenario live twice, with visual odometry (as written) and with
# --wheel-odometry. A format exports the same scenario and seed and replays the export twice:
# with the command its README gives (visual odometry, slam_params.json) and with the main README's
# `--odometry DATASET/odometry.csv` (the replay input is the folder; for rosbag the README names
# DATASET/data.bag, so both ways in are run). Each replay's metrics, map, trajectories and per-frame classes
# must equal those of the matching live run, byte for byte.
# With GOLDEN_DIR (and SRC) the fixture also records the scenario, and the recording and every
# export must match their digests there (record_round_trip_lab.sha256, export_FORMAT.sha256), so a
# refactoring that changes a byte of a recording or an export fails; WRITE_GOLDEN=1 writes them.
cmake_minimum_required(VERSION 3.22)  # policies of this era in -P scripts (IN_LIST)
include(${CMAKE_CURRENT_LIST_DIR}/digests.cmake)

# Recordings and exports name the scenario as given (frames.rlog's header, the README): from the
# source folder, by a relative path, so their digests do not depend on where the clone is.
set(scenario_arg ${SCENARIO})
set(workdir ${CMAKE_CURRENT_BINARY_DIR})
if(GOLDEN_DIR)
  file(RELATIVE_PATH scenario_arg ${SRC} ${SCENARIO})
  set(workdir ${SRC})
endif()

function(ratsim)
  execute_process(COMMAND ${RATSIM} ${ARGN} --quiet WORKING_DIRECTORY ${workdir}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
  message("${o}${e}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ratsim ${ARGN} exited with ${rc}")
  endif()
endfunction()

function(expect_same_bytes a b)
  file(SHA256 ${a} ha)
  file(SHA256 ${b} hb)
  if(NOT ha STREQUAL hb)
    message(FATAL_ERROR "${FORMAT} round trip: ${b} differs from the live run's ${a}")
  endif()
endfunction()

function(expect_same_run live replay)
  foreach(f metrics.json experience_map.json trajectory.txt trajectory_final.txt groundtruth.txt frame_classes.csv)
    expect_same_bytes(${live}/${f} ${replay}/${f})
  endforeach()
  file(READ ${replay}/summary.json summary)
  string(JSON rule GET "${summary}" evaluation_rule)
  if(NOT rule MATCHES "evaluation.json$")
    message(FATAL_ERROR "${FORMAT} replay did not score by the export's evaluation.json: ${rule}")
  endif()
endfunction()

if(FORMAT STREQUAL "live")
  file(REMOVE_RECURSE ${OUT}/live_visual ${OUT}/live_wheel)
  ratsim(run ${SCENARIO} --out ${OUT}/live_visual)
  ratsim(run ${SCENARIO} --wheel-odometry --out ${OUT}/live_wheel)
  file(READ ${OUT}/live_visual/metrics.json live)
  string(JSON tp GET "${live}" precision_recall tp)
  string(JSON links GET "${live}" map links)
  if(tp LESS 100 OR links LESS 2)
    message(FATAL_ERROR "round trip scenario recalls too little to test anything (${tp} true positives, ${links} links)")
  endif()
  if(GOLDEN_DIR)
    file(REMOVE_RECURSE ${OUT}/recording)
    ratsim(record ${scenario_arg} --out ${OUT}/recording)
    ratsim_check_digests(${OUT}/recording ${GOLDEN_DIR}/record_round_trip_lab.sha256 ${SRC} "${WRITE_GOLDEN}" PER_FOLDER)
  endif()
  return()
endif()

set(data ${OUT}/${FORMAT})
file(REMOVE_RECURSE ${data} ${data}_replay_visual ${data}_replay_wheel)
ratsim(export ${scenario_arg} --format ${FORMAT} --out ${data})
if(GOLDEN_DIR)
  ratsim_check_digests(${data} ${GOLDEN_DIR}/export_${FORMAT}.sha256 ${SRC} "${WRITE_GOLDEN}" PER_FOLDER)
endif()
expect_same_bytes(${OUT}/live_visual/params.json ${data}/slam_params.json)

# The export's README states the command that replays it as the live run: run exactly that.
file(STRINGS ${data}/README.md commands REGEX "^ +ratsim replay DATASET[/ ]")
list(LENGTH commands n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "${data}/README.md: expected one replay command, found ${n}")
endif()
string(STRIP "${commands}" command)
string(REPLACE "DATASET" "${data}" command "${command}")
separate_arguments(args UNIX_COMMAND "${command}")
list(REMOVE_AT args 0)  # "ratsim"
ratsim(${args} --out ${data}_replay_visual)
expect_same_run(${OUT}/live_visual ${data}_replay_visual)

ratsim(replay ${data} --params ${OUT}/live_wheel/params.json --odometry ${data}/odometry.csv
       --out ${data}_replay_wheel)
expect_same_run(${OUT}/live_wheel ${data}_replay_wheel)
message("${FORMAT} round trip: replays with visual and with wheel odometry byte-identical to the live runs")
