# Runs one harness for SECONDS over a fresh copy of its seeds (SEEDS from the tree, GENERATED
# from make_fuzz_seeds) in WORK, and fails on any finding; the input is kept in WORK/artifacts.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/corpus ${WORK}/artifacts)
file(GLOB seeds ${SEEDS}/* ${GENERATED}/*)
if(seeds)
  file(COPY ${seeds} DESTINATION ${WORK}/corpus)
endif()
# -timeout: one input taking this many seconds counts as a hang (the sanitizers slow everything
# several times). -rss_limit_mb bounds the whole process, -malloc_limit_mb any single allocation.
execute_process(COMMAND ${FUZZER} -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=2048
                        -malloc_limit_mb=${MALLOC_MB} -print_final_stats=1
                        -artifact_prefix=${WORK}/artifacts/ ${WORK}/corpus
                WORKING_DIRECTORY ${WORK}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER}: finding (exit ${rc}); the input is in ${WORK}/artifacts/")
endif()
