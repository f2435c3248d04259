# A real regression must trip a CI bound: one CI scenario run with the SLAM deliberately broken
# (--set, e.g. T_D doubled) must exit 1, the code of a failing bound, and bounds.json must name
# each bound in FAILS as failed. The unmodified run passing is the scenario test's part
# (run_scenario.cmake).
#   cmake -DRATSIM=exe -DSCENARIO=file.yaml -DOUT=dir -DSET=group.field=value
#         -DFAILS=metric[,metric...] -P degraded_slam.cmake
cmake_minimum_required(VERSION 3.22)  # string(JSON)
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${RATSIM} run ${SCENARIO} --check --quiet --out ${OUT} --set ${SET}
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
message("${stdout}${stderr}")
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "ratsim run ${SCENARIO} --set ${SET} exited with ${rc}, not 1 (a failing bound)")
endif()
file(READ ${OUT}/bounds.json bounds)
string(JSON all_pass GET "${bounds}" pass)
if(all_pass)
  message(FATAL_ERROR "${OUT}/bounds.json: pass is true although the run exited 1")
endif()
string(JSON n LENGTH "${bounds}" bounds)
math(EXPR last "${n} - 1")
set(failed "")
foreach(i RANGE ${last})
  string(JSON metric GET "${bounds}" bounds ${i} metric)
  string(JSON pass GET "${bounds}" bounds ${i} pass)
  if(NOT pass)
    list(APPEND failed ${metric})
  endif()
endforeach()
string(REPLACE "," ";" expected "${FAILS}")
foreach(metric ${expected})
  if(NOT metric IN_LIST failed)
    message(FATAL_ERROR "--set ${SET}: bound ${metric} passed (failed: ${failed})")
  endif()
endforeach()
message("--set ${SET} fails the bounds ${failed}, as it should")
