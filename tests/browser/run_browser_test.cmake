# Headless-browser test of report.html (label `browser`): writes three run folders with ratsim
# (a short live run, the demo replay, a two-trial sweep), opens each report in Chromium with
# report_browser_test.mjs and fails on an image that does not decode, a failed request, a
# script error or a table that disagrees with the folder's files; then the script's self-test
# shows that broken copies of a report do fail.
#   cmake -DRATSIM=exe -DSRC=tests/browser -DOUT=dir -DNODE=node -DNPM=npm [-DCHROMIUM=exe]
#         -P run_browser_test.cmake
# -DMISSING=why: CMake found no browser or node; fail saying so rather than skip.
include(${CMAKE_CURRENT_LIST_DIR}/../node_test.cmake)
ratsim_node_script_start(run_browser_test.cmake RATSIM SRC OUT NODE NPM)
if(NOT CHROMIUM)
  set(CHROMIUM /usr/bin/chromium)
endif()
string(TIMESTAMP t0 "%s")

# (a) playwright-core from the lock file, into the build folder.
set(npm_dir ${OUT}/npm)
ratsim_npm_ci(${SRC} ${npm_dir} ${NPM} report_browser_test.mjs)

# (b) The run folders, anew: a report left from an earlier run must not be the one checked.
foreach(name ci_run demo sweep screenshots)
  file(REMOVE_RECURSE ${OUT}/${name})
endforeach()
# 20 s of lab_short: no loop closure yet, so the page also shows an n/a metric; the demo has one.
ratsim_step(run run ${ROOT}/scenarios/ci/lab_short.yaml --duration 20 --out ${OUT}/ci_run --quiet)
ratsim_step(replay replay --demo --out ${OUT}/demo --quiet)
ratsim_step(sweep sweep ${SRC}/sweep_lab_short.yaml --param templates.default_threshold=0.04,0.06
            --out ${OUT}/sweep --quiet)
string(TIMESTAMP t1 "%s")
math(EXPR runs_s "${t1} - ${t0}")
message("run folders written in ${runs_s} s")

set(folders "")
set(missing "")
foreach(pair ci_run:run demo:replay sweep:sweep)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 name)
  list(GET pair 1 command)
  set(dir ${OUT}/${name})
  # `ratsim report` rewrites plots/ and report.html; only for a folder its command left without.
  set(why "")
  if(NOT EXISTS ${dir}/report.html)
    execute_process(COMMAND ${RATSIM} report ${dir} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    string(STRIP "${out}${err}" why)
  endif()
  if(EXISTS ${dir}/report.html)
    list(APPEND folders ${dir})
  else()
    string(APPEND missing "\n  ${dir}: `ratsim ${command}` wrote no report.html, and `ratsim report` on it said: ${why}")
  endif()
endforeach()

# (c) The browser checks, then the self-test (broken copies must fail) on the live run and, for
# its Sweep section, on the sweep.
if(folders)
  execute_process(COMMAND ${NODE} ${npm_dir}/report_browser_test.mjs --chromium ${CHROMIUM}
                          --screenshots ${OUT}/screenshots ${folders}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "report_browser_test.mjs exited with ${rc} (screenshots in ${OUT}/screenshots)")
  endif()
  set(self_test "")
  foreach(dir ${OUT}/ci_run ${OUT}/sweep)
    if(dir IN_LIST folders)
      list(APPEND self_test ${dir})
    endif()
  endforeach()
  execute_process(COMMAND ${NODE} ${npm_dir}/report_browser_test.mjs --chromium ${CHROMIUM} --self-test ${self_test}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "report_browser_test.mjs --self-test exited with ${rc}: the checks miss a broken report")
  endif()
endif()
string(TIMESTAMP t2 "%s")
math(EXPR total_s "${t2} - ${t0}")
message("browser test took ${total_s} s")
if(missing)
  message(FATAL_ERROR "a run folder has no report to check:${missing}")
endif()
