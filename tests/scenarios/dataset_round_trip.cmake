# Export -> import -> evaluation reproduces the live run (issue: dataset interop).
#   cmake -DRATSIM=exe -DSCENARIO=file.yaml -DOUT=dir -P dataset_round_trip.cmake
# The scenario runs live; the same scenario and seed are exported as EuRoC, TUM RGB-D and KITTI and
# each export is replayed with the live run's params.json and the export's odometry.csv.
# - EuRoC carries the body's truth, which the live run scores: metrics.json, the experience map,
#   the trajectory and the per-frame classes must be byte-identical.
# - TUM RGB-D and KITTI carry the camera's truth (the Kinect sits ahead of the body's centre;
#   KITTI's in the first image's frame): the map,
#   trajectory and classes are identical, and so are the precision-recall, error-recall and
#   loop-closure counts; only the distances in metres move by the mount offset.
function(ratsim)
  execute_process(COMMAND ${RATSIM} ${ARGN} --quiet RESULT_VARIABLE rc OUTPUT_VARIABLE o ERROR_VARIABLE e)
  message("${o}${e}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ratsim ${ARGN} exited with ${rc}")
  endif()
endfunction()

function(expect_same_bytes a b)
  file(SHA256 ${a} ha)
  file(SHA256 ${b} hb)
  if(NOT ha STREQUAL hb)
    message(FATAL_ERROR "round trip changed ${b} (against ${a})")
  endif()
endfunction()

file(REMOVE_RECURSE ${OUT})
ratsim(run ${SCENARIO} --out ${OUT}/live)
foreach(format euroc tum kitti)
  ratsim(export ${SCENARIO} --format ${format} --out ${OUT}/${format})
  ratsim(replay ${OUT}/${format} --params ${OUT}/live/params.json --odometry ${OUT}/${format}/odometry.csv
         --out ${OUT}/${format}_replay)
  file(READ ${OUT}/${format}_replay/summary.json summary)
  string(JSON rule GET "${summary}" evaluation_rule)
  if(NOT rule MATCHES "evaluation.json$")
    message(FATAL_ERROR "${format} replay did not score by the export's evaluation.json: ${rule}")
  endif()
  foreach(f experience_map.json trajectory.txt frame_classes.csv)
    expect_same_bytes(${OUT}/live/${f} ${OUT}/${format}_replay/${f})
  endforeach()
endforeach()
expect_same_bytes(${OUT}/live/metrics.json ${OUT}/euroc_replay/metrics.json)

file(READ ${OUT}/live/metrics.json live)
foreach(format tum kitti)
file(READ ${OUT}/${format}_replay/metrics.json tum)
foreach(path "precision_recall;tp" "precision_recall;fp" "precision_recall;tn" "precision_recall;fn"
        "error_recall;tp" "error_recall;fp" "loop_closure;recall" "map;experiences" "map;links")
  string(JSON a GET "${live}" ${path})
  string(JSON b GET "${tum}" ${path})
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "${format} round trip: metrics ${path} ${b}, live ${a}")
  endif()
endforeach()
endforeach()
string(JSON tp GET "${live}" precision_recall tp)
if(tp LESS 100)
  message(FATAL_ERROR "round trip scenario recalls too little to test anything (${tp} true positives)")
endif()
message("round trip: EuRoC replay byte-identical to the live run, TUM and KITTI replays identical counts (${tp} TP)")
