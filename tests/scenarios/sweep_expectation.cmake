# Seed 000/001's claim as a regression test: over a T_D sweep of one recording, visual expectation
# reaches at least the recall of no expectation at matched precision.
#   cmake -DRATSIM=exe -DSCENARIO=file.yaml -DOUT=dir -DFLOOR=0.95 -P sweep_expectation.cmake
execute_process(COMMAND ${RATSIM} sweep ${SCENARIO} --out ${OUT} --quiet --min-precision ${FLOOR}
                        --param templates.default_threshold=0.02:0.08:0.01
                        --param templates.expectation=true,false
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
message("${stdout}${stderr}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ratsim sweep exited with ${rc}")
endif()
file(READ ${OUT}/sweep.json sweep)
foreach(group true false)
  string(JSON found_${group} ERROR_VARIABLE err GET "${sweep}" groups "templates.expectation=${group}" found)
  if(err OR NOT found_${group})
    set(recall_${group} 0)
  else()
    string(JSON recall_${group} GET "${sweep}" groups "templates.expectation=${group}" recall_at_precision)
  endif()
endforeach()
message("recall at precision >= ${FLOOR}: expectation ${recall_true}, none ${recall_false}")
if(NOT found_true)
  message(FATAL_ERROR "no T_D reaches precision ${FLOOR} with expectation")
endif()
if(recall_true LESS recall_false)
  message(FATAL_ERROR "expectation's recall ${recall_true} is below no expectation's ${recall_false}")
endif()
