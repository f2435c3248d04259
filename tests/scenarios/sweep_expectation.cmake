# The claim of Milford et al. 2011 and Milford & Wyeth 2010 as a regression test: over a T_D sweep
# of one recording, visual expectation recalls more than no expectation at the same T_D.
#   cmake -DRATSIM=exe -DSCENARIO=file.yaml -DOUT=dir -DFLOOR=0.95 -DMARGIN=0.04
#         [-DRECORDING=dir] [-DTD=0.02:0.08:0.01] [-DMAX_ERROR_M=1.0] -P sweep_expectation.cmake
# Over the T_D values at which both groups reach precision >= FLOOR (at least three of them), the
# mean of recall(expectation) - recall(none) must be at least MARGIN: a tie, or expectation
# switched off, fails (docs/reproduction.md gives the values over three seeds). Best recall at
# matched precision is printed, not checked: in the simulated park it is a tie (0.933 vs 0.932),
# since without expectation a higher T_D buys the same recall.
# With MAX_ERROR_M the claim is Milford et al. 2011's instead: at a matched mean recall error, the
# best recall of a trial whose mean recall error is at most MAX_ERROR_M, expectation's must exceed
# no expectation's by at least MARGIN (FLOOR is then only the floor of the sweep's printed "best
# recall"; docs/aliased_park.md).
if(NOT TD)
  set(TD 0.02:0.08:0.01)
endif()
set(source "")
if(RECORDING)
  set(source --recording ${RECORDING})
endif()
execute_process(COMMAND ${RATSIM} sweep ${SCENARIO} --out ${OUT} --quiet --min-precision ${FLOOR}
                        ${source}
                        --param templates.default_threshold=${TD}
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

# A non-negative number as written in trials.csv ("0.94", "12.3", "2.5e-05") in thousandths.
function(to_milli value out)
  if(value MATCHES "^[0-9.]+e-[0-9]+$")
    set(${out} 0 PARENT_SCOPE)  # below a thousandth
    return()
  endif()
  if(NOT value MATCHES "^[0-9]+(\\.[0-9]*)?$")
    message(FATAL_ERROR "trials.csv: '${value}' is not a non-negative decimal")
  endif()
  string(REGEX MATCH "^[0-9]+" whole "${value}")
  set(decimals "")
  if(value MATCHES "\\.([0-9]*)$")
    set(decimals "${CMAKE_MATCH_1}")
  endif()
  string(SUBSTRING "${decimals}000" 0 3 frac)
  string(REGEX REPLACE "^0+" "" whole "${whole}")
  string(REGEX REPLACE "^0+" "" frac "${frac}")
  if(whole STREQUAL "")
    set(whole 0)
  endif()
  if(frac STREQUAL "")
    set(frac 0)
  endif()
  math(EXPR milli "${whole} * 1000 + ${frac}")
  set(${out} ${milli} PARENT_SCOPE)
endfunction()

# trials.csv: label,group,td,precision,recall,recall_all_frames,mean_error_m,... (labels hold no
# commas).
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
  list(GET cols 6 error)
  if(NOT error STREQUAL "")
    to_milli(${error} error_${g}_${td})
  endif()
  list(APPEND tds ${td})
endforeach()
list(REMOVE_DUPLICATES tds)

if(MAX_ERROR_M)
  to_milli(${MAX_ERROR_M} max_error)
  to_micro(${MARGIN} margin)
  foreach(g true false)
    set(best_${g} -1)
    set(best_td_${g} none)
    foreach(td IN LISTS tds)
      if(NOT DEFINED error_${g}_${td})
        continue()
      endif()
      message("expectation=${g} T_D ${td}: recall ${recall_${g}_${td}} ppm, mean error "
              "${error_${g}_${td}} mm, precision ${precision_${g}_${td}} ppm")
      if(NOT error_${g}_${td} GREATER max_error AND recall_${g}_${td} GREATER best_${g})
        set(best_${g} ${recall_${g}_${td}})
        set(best_td_${g} ${td})
      endif()
    endforeach()
  endforeach()
  if(best_true LESS 0)
    message(FATAL_ERROR "no trial with expectation reaches a mean recall error of ${MAX_ERROR_M} m")
  endif()
  if(best_false LESS 0)
    set(best_false 0)  # no trial without expectation is that accurate: recall 0 at this error
  endif()
  math(EXPR gain "${best_true} - ${best_false}")
  message("best recall at mean recall error <= ${MAX_ERROR_M} m: expectation ${best_true} ppm "
          "(T_D ${best_td_true}), none ${best_false} ppm (T_D ${best_td_false}); gain ${gain} ppm "
          "(margin ${margin} ppm)")
  if(gain LESS margin)
    message(FATAL_ERROR "expectation's recall gain at matched mean recall error, ${gain} ppm, is "
                        "below the margin of ${margin} ppm")
  endif()
  return()
endif()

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
