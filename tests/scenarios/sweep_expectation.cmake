# The claim of Milford et al. 2011 and Milford & Wyeth 2010 as a regression test: over a T_D sweep
# of one recording, visual expectation recalls more than no expectation at the same T_D.
#   cmake -DRATSIM=exe -DSCENARIO=file.yaml -DOUT=dir -DFLOOR=0.95 -DMARGIN=0.04
#         [-DRECORDING=dir] -P sweep_expectation.cmake
# Over the T_D values at which both groups reach precision >= FLOOR (at least three of them), the
# mean of recall(expectation) - recall(none) must be at least MARGIN: a tie, or expectation
# switched off, fails (docs/reproduction.md gives the values over three seeds). Best recall at
# matched precision is printed, not checked: in the simulated park it is a tie (0.933 vs 0.932),
# since without expectation a higher T_D buys the same recall.
set(source "")
if(RECORDING)
  set(source --recording ${RECORDING})
endif()
execute_process(COMMAND ${RATSIM} sweep ${SCENARIO} --out ${OUT} --quiet --min-precision ${FLOOR}
                        ${source}
                        --param templates.default_threshold=0.02:0.08:0.01
                        --param templates.expectation=true,false
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
message("${stdout}${stderr}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ratsim sweep exited with ${rc}")
endif()

# A value in [0, 1] as written in trials.csv ("1", "0.3536...") in millionths: CMake's math() has
# integers only.
function(to_micro value out)
  if(NOT value MATCHES "^[01](\\.[0-9]*)?$")
    message(FATAL_ERROR "trials.csv: '${value}' is not a number in [0, 1]")
  endif()
  string(SUBSTRING "${value}" 0 1 whole)
  string(SUBSTRING "${value}" 1 -1 decimals)
  string(REPLACE "." "" decimals "${decimals}")
  string(SUBSTRING "${decimals}000000" 0 6 frac)
  string(REGEX MATCH "[1-9][0-9]*$" frac "${frac}")  # no leading zeros
  if(frac STREQUAL "")
    set(frac 0)
  endif()
  math(EXPR micro "${whole} * 1000000 + ${frac}")
  set(${out} ${micro} PARENT_SCOPE)
endfunction()

# trials.csv: label,group,td,precision,recall,... (labels hold no commas).
file(STRINGS ${OUT}/trials.csv rows)
list(REMOVE_AT rows 0)
set(tds "")
foreach(row IN LISTS rows)
  string(REPLACE "," ";" cols "${row}")
  list(GET cols 1 group)
  list(GET cols 2 td)
  list(GET cols 3 precision)
  list(GET cols 4 recall)
  if(group STREQUAL "templates.expectation=true")
    set(g true)
  elseif(group STREQUAL "templates.expectation=false")
    set(g false)
  else()
    message(FATAL_ERROR "trials.csv: unexpected group '${group}'")
  endif()
  if(precision STREQUAL "" OR recall STREQUAL "")
    continue()  # no recalls at all: not scored
  endif()
  to_micro(${precision} precision_${g}_${td})
  to_micro(${recall} recall_${g}_${td})
  list(APPEND tds ${td})
endforeach()
list(REMOVE_DUPLICATES tds)

to_micro(${FLOOR} floor)
to_micro(${MARGIN} margin)
set(compared 0)
set(gain_sum 0)
foreach(td IN LISTS tds)
  if(NOT DEFINED recall_true_${td} OR NOT DEFINED recall_false_${td})
    continue()
  endif()
  math(EXPR gain "${recall_true_${td}} - ${recall_false_${td}}")
  if(precision_true_${td} LESS floor OR precision_false_${td} LESS floor)
    message("T_D ${td}: recall gain ${gain} ppm, not compared (precision below ${FLOOR})")
    continue()
  endif()
  message("T_D ${td}: recall gain ${gain} ppm (expectation ${recall_true_${td}}, none ${recall_false_${td}})")
  math(EXPR compared "${compared} + 1")
  math(EXPR gain_sum "${gain_sum} + ${gain}")
endforeach()

file(READ ${OUT}/sweep.json sweep)
foreach(group true false)
  string(JSON best_${group} ERROR_VARIABLE err GET "${sweep}" groups "templates.expectation=${group}"
         recall_at_precision)
endforeach()
message("best recall at precision >= ${FLOOR} (not checked): expectation ${best_true}, none ${best_false}")

if(compared LESS 3)
  message(FATAL_ERROR "only ${compared} T_D values reach precision ${FLOOR} in both groups (need 3)")
endif()
math(EXPR mean_gain "${gain_sum} / ${compared}")
message("mean recall gain over ${compared} T_D values: ${mean_gain} ppm (margin ${margin} ppm)")
if(mean_gain LESS margin)
  message(FATAL_ERROR "expectation's mean recall gain at equal T_D, ${mean_gain} ppm, is below the "
                      "margin of ${margin} ppm")
endif()
