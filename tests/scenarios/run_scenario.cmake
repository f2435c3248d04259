# Runs one scenario end to end for ctest and checks what every run must satisfy.
#   cmake -DRATSIM=exe -DSCENARIO=file.yaml -DOUT=dir [-DTWICE=1 | -DSAME_AS=dir] -P run_scenario.cmake
# - `ratsim run --check` exits non-zero when a bound of the scenario fails (or on any error);
# - the experience-map trajectory holds no NaN or infinity;
# - TWICE: a second run of the same scenario and seed gives identical bytes in every output
#   except timing.json (wall-clock times) and report.html, which shows them;
# - SAME_AS=dir: as TWICE, with dir (another process's run of the same scenario and seed, e.g. the
#   stress test's) as the first run;
# - GOLDEN=file.sha256 (with SRC=source dir): every output has the digest the file lists, the
#   source and run folder paths in summary.json, summary.txt and scenario.yaml written as <src>
#   and <out>. So a refactoring that changes any byte of any output fails here. WRITE_GOLDEN=1
#   writes the file instead (tests/scenarios/golden/README.md: when and how to regenerate).
cmake_minimum_required(VERSION 3.22)  # policies of this era in -P scripts (IN_LIST)
function(run_once out)
  execute_process(COMMAND ${RATSIM} run ${SCENARIO} --check --quiet --out ${out}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  message("${stdout}${stderr}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ratsim run ${SCENARIO} exited with ${rc}")
  endif()
  file(READ ${out}/trajectory.txt traj)
  string(TOLOWER "${traj}" traj)
  string(FIND "${traj}" "nan" nan_at)
  string(FIND "${traj}" "inf" inf_at)
  if(NOT nan_at EQUAL -1 OR NOT inf_at EQUAL -1)
    message(FATAL_ERROR "${out}/trajectory.txt holds NaN or infinity")
  endif()
endfunction()

run_once(${OUT})
if(TWICE OR SAME_AS)
  if(SAME_AS)
    set(first ${SAME_AS})
  else()
    set(first ${OUT}.first)
    file(REMOVE_RECURSE ${first})
    file(RENAME ${OUT} ${first})
    run_once(${OUT})
  endif()
  file(GLOB_RECURSE files RELATIVE ${OUT} ${OUT}/*)
  file(GLOB_RECURSE first_files RELATIVE ${first} ${first}/*)
  if(NOT files STREQUAL first_files)
    message(FATAL_ERROR "not reproducible: ${OUT} and ${first} hold different files")
  endif()
  list(LENGTH files n)
  foreach(f ${files})
    # timing.json holds wall-clock times; report.html shows them (its figures are compared as
    # the files in plots/).
    # The page and its sample thumbnails only present what the other files hold (JPEG bytes may
    # differ between libjpeg builds).
    if(f STREQUAL "timing.json" OR f STREQUAL "report.html" OR f MATCHES "^samples/")
      continue()
    endif()
    if(f MATCHES "^(summary\\.json|summary\\.txt|scenario\\.yaml)$")
      # These name the run folder: compare them with it written as <out>.
      file(READ ${OUT}/${f} a)
      file(READ ${first}/${f} b)
      string(REPLACE "${OUT}" "<out>" a "${a}")
      string(REPLACE "${first}" "<out>" b "${b}")
      string(REPLACE "${OUT}" "<out>" b "${b}")
    else()
      file(SHA256 ${OUT}/${f} a)
      file(SHA256 ${first}/${f} b)
    endif()
    if(NOT a STREQUAL b)
      message(FATAL_ERROR "not reproducible: ${f} differs between two runs of ${SCENARIO}")
    endif()
  endforeach()
  message("identical bytes in ${n} files (timing.json aside) as ${first}")
endif()

if(GOLDEN)
  include(${CMAKE_CURRENT_LIST_DIR}/digests.cmake)
  ratsim_check_digests(${OUT} ${GOLDEN} ${SRC} "${WRITE_GOLDEN}")
endif()
