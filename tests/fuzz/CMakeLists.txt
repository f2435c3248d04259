# libFuzzer harnesses (RATSIM_FUZZ=ON, clang): one per input format the tools read. Each is a
# ctest with label `fuzz` that fuzzes a fresh copy of its seed corpus (corpus/<name>/ plus the
# binary seeds make_fuzz_seeds writes from the current writers) for RATSIM_FUZZ_SECONDS and fails
# on any finding: crash, sanitizer report, uncaught non-std exception, slow input, or an
# allocation above RATSIM_FUZZ_MALLOC_MB.
set(RATSIM_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz test fuzzes")
set(RATSIM_FUZZ_MALLOC_MB 512 CACHE STRING "Largest single allocation a fuzzed input may make, MB")

# Seeds the project's writers make (map states, frame logs, parameter files, encoded images),
# written at build time so they never go stale.
add_executable(make_fuzz_seeds make_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE ratslam ratslam_io ratsim::sim opencv_imgproc opencv_imgcodecs)
ratsim_target_options(make_fuzz_seeds)
set(generated_seeds ${CMAKE_CURRENT_BINARY_DIR}/generated_seeds)
add_custom_command(OUTPUT ${generated_seeds}/stamp
                   COMMAND ${CMAKE_COMMAND} -E remove_directory ${generated_seeds}
                   COMMAND make_fuzz_seeds ${generated_seeds}
                   COMMAND ${CMAKE_COMMAND} -E touch ${generated_seeds}/stamp
                   DEPENDS make_fuzz_seeds
                   COMMENT "Writing the binary fuzz seeds")
add_custom_target(fuzz_seeds DEPENDS ${generated_seeds}/stamp)

# `cmake --build B --target fuzz` builds every harness and the seeds, nothing else.
add_custom_target(fuzz DEPENDS fuzz_seeds)

# ratsim_fuzzer(NAME LIBS lib ...): NAME_fuzz.cpp -> NAME_fuzz, and the ctest fuzz_NAME.
function(ratsim_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE ${ARG_LIBS})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  ratsim_target_options(${name}_fuzz)
  add_dependencies(fuzz ${name}_fuzz)
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${name}_fuzz>
                   -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   -DGENERATED=${generated_seeds}/${name}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/run/${name}
                   -DSECONDS=${RATSIM_FUZZ_SECONDS} -DMALLOC_MB=${RATSIM_FUZZ_MALLOC_MB}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  # Mesa's driver keeps allocations for the process lifetime (tests/lsan.supp).
  set(env "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
  # The harnesses write every input to files: on a RAM disk that runs about ten times faster
  # than on a disk.
  if(IS_DIRECTORY /dev/shm)
    list(APPEND env TMPDIR=/dev/shm)
  endif()
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 0 ENVIRONMENT "${env}")
endfunction()

# The frame log harness repairs CRCs with zlib.
find_package(ZLIB REQUIRED)

ratsim_fuzzer(scenario LIBS ratsim::scenarios)
ratsim_fuzzer(params_json LIBS ratslam_io)
ratsim_fuzzer(map_state LIBS ratslam)
ratsim_fuzzer(frame_log LIBS ratsim::sim ZLIB::ZLIB)
ratsim_fuzzer(tum_rgbd LIBS ratsim_cli)
ratsim_fuzzer(euroc LIBS ratsim_cli)
ratsim_fuzzer(kitti LIBS ratsim_cli)
ratsim_fuzzer(odometry_csv LIBS ratsim_cli)
ratsim_fuzzer(tum_trajectory LIBS ratsim_cli)
ratsim_fuzzer(image_sequence LIBS ratsim_cli)
