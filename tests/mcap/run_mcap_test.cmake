# MCAP interop test (label `interop`): writes a live lab run and a park flight with --mcap and an
# export --format mcap of export_lab.yaml, then reads each file with validate_mcap.mjs (the
# reference @mcap/core reader, indexed and streaming) against the folder's own frame counts, and
# runs its self-test: broken copies of the lab run must fail.
#   cmake -DRATSIM=exe -DSRC=tests/mcap -DOUT=dir -DNODE=node -DNPM=npm -P run_mcap_test.cmake
# -DMISSING=why: CMake found no node or npm; fail saying so rather than skip.
include(${CMAKE_CURRENT_LIST_DIR}/../node_test.cmake)
ratsim_node_script_start(run_mcap_test.cmake RATSIM SRC OUT NODE NPM)
string(TIMESTAMP t0 "%s")

# (a) @mcap/core and fzstd from the lock file, into the build folder.
set(npm_dir ${OUT}/npm)
ratsim_npm_ci(${SRC} ${npm_dir} ${NPM} validate_mcap.mjs)

# (b) The three folders, anew: a file left from an earlier run must not be the one checked.
foreach(name lab park export)
  file(REMOVE_RECURSE ${OUT}/${name})
endforeach()
ratsim_step("run lab" run ${ROOT}/scenarios/ci/lab_short.yaml --duration 20 --mcap --out ${OUT}/lab --quiet)
ratsim_step("run park" run ${ROOT}/scenarios/ci/aerial_park_short.yaml --duration 20 --mcap --out ${OUT}/park --quiet)
ratsim_step(export export ${SRC}/export_lab.yaml --format mcap --out ${OUT}/export --quiet)
string(TIMESTAMP t1 "%s")
math(EXPR write_s "${t1} - ${t0}")
message("MCAP files written in ${write_s} s")

# (c) The reader's checks, then its self-test.
execute_process(COMMAND ${NODE} ${npm_dir}/validate_mcap.mjs --run ${OUT}/lab ${OUT}/park --export ${OUT}/export
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "validate_mcap.mjs exited with ${rc}")
endif()
execute_process(COMMAND ${NODE} ${npm_dir}/validate_mcap.mjs --self-test ${OUT}/lab RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "validate_mcap.mjs --self-test exited with ${rc}: the checks miss a broken file")
endif()
string(TIMESTAMP t2 "%s")
math(EXPR total_s "${t2} - ${t0}")
message("MCAP interop test took ${total_s} s")
