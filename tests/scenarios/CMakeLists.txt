ratsim_unit_test(scenarios_test SOURCES evaluation_test.cpp LIBS ratsim::scenarios)
ratsim_unit_test(scenario_file_test SOURCES scenario_test.cpp LIBS ratsim::scenarios)
ratsim_unit_test(runner_test SOURCES runner_test.cpp LIBS ratsim::scenarios)

# Scenario regression tests (label `scenario`): each short scenario of scenarios/ci run end to end
# against the bounds in its file. Stress tests (label `stress`): drops, darkness, noise frames and
# silent sensors must not crash the run, produce NaN or break the bounds. The determinism tests
# (below) check bit-for-bit reproducibility between two processes.
function(ratsim_scenario_test label file)
  get_filename_component(name ${file} NAME_WE)
  set(extra "")
  if(ARGN)
    set(extra ${ARGN})
  endif()
  # The digests of every output, from before a refactoring (run_scenario.cmake, GOLDEN).
  set(golden ${CMAKE_CURRENT_SOURCE_DIR}/golden/${label}_${name}.sha256)
  if(EXISTS ${golden})
    list(APPEND extra -DGOLDEN=${golden} -DSRC=${PROJECT_SOURCE_DIR})
  endif()
  add_test(NAME ${label}.${name}
           COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim> -DSCENARIO=${file}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/${label}_${name} ${extra}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_scenario.cmake)
  set_tests_properties(${label}.${name} PROPERTIES LABELS ${label} TIMEOUT 1200 FIXTURES_SETUP scenario_runs)
endfunction()
file(GLOB ci_scenarios CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/ci/*.yaml)
foreach(f ${ci_scenarios})
  ratsim_scenario_test(scenario ${f})
endforeach()
file(GLOB stress_scenarios CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/stress/*.yaml)
foreach(f ${stress_scenarios})
  ratsim_scenario_test(stress ${f})
endforeach()
# docs/reproduction.md's CI tables regenerated from the runs above (each scenario at its own
# random_seed, `ratsim reproduce --from-runs`): the change-of-conditions table must match exactly;
# in the spread-over-seeds table every own-seed cell and every bound, and the own seed's value
# must lie within the doc's min and max. The other seeds' columns come from `ratsim reproduce
# --ci --seeds 1,2,3` (label reproduce, below). The fixture runs every scenario and stress test first.
add_test(NAME scenario.reproduction_doc
         COMMAND ratsim reproduce --ci --scenarios ${PROJECT_SOURCE_DIR}/scenarios --seeds own
                 --from-runs ${CMAKE_CURRENT_BINARY_DIR}/runs --check-doc ${PROJECT_SOURCE_DIR}/docs/reproduction.md)
set_tests_properties(scenario.reproduction_doc PROPERTIES LABELS scenario TIMEOUT 300
                     FIXTURES_REQUIRED scenario_runs)
# Every CI and stress scenario at seeds 1, 2, 3 and its own (~40 runs, ~1 h on 2 cores): the
# spread the bounds are set from, checked against the whole doc table. Label `reproduce` and
# `long`, so the default `ctest -LE 'benchmark|long'` leaves it out.
add_test(NAME reproduce.ci_seeds
         COMMAND ratsim reproduce --ci --scenarios ${PROJECT_SOURCE_DIR}/scenarios --seeds 1,2,3 --quiet --jobs 2
                 --out ${CMAKE_CURRENT_BINARY_DIR}/runs_reproduce --check-doc ${PROJECT_SOURCE_DIR}/docs/reproduction.md)
set_tests_properties(reproduce.ci_seeds PROPERTIES LABELS "reproduce;long" TIMEOUT 14400)
# A second process runs the stress test's scenario: every byte of the two run folders must agree
# (the stress test's own run is the first; its fixture runs it when this test is run alone).
add_test(NAME determinism.lab_noise_frames
         COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim>
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/scenarios/stress/lab_noise_frames.yaml
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/determinism
                 -DSAME_AS=${CMAKE_CURRENT_BINARY_DIR}/runs/stress_lab_noise_frames
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_scenario.cmake)
set_tests_properties(stress.lab_noise_frames PROPERTIES FIXTURES_SETUP "scenario_runs;lab_noise_frames_run")
set_tests_properties(determinism.lab_noise_frames PROPERTIES LABELS "scenario;determinism" TIMEOUT 1200
                     FIXTURES_REQUIRED lab_noise_frames_run)
# Every camera effect on (motion blur, vignetting, auto-exposure, JPEG, analog video): same bytes.
add_test(NAME determinism.camera_effects_lab
         COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim>
                 -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/data/camera_effects_lab.yaml
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/determinism_camera_effects -DTWICE=1
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_scenario.cmake)
set_tests_properties(determinism.camera_effects_lab PROPERTIES LABELS "scenario;determinism" TIMEOUT 600)
add_test(NAME scenario.expectation_sweep_aerial_park_short
         COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim>
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/scenarios/ci/aerial_park_short.yaml
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/expectation_sweep -DFLOOR=0.95 -DMARGIN=0.04
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep_expectation.cmake)
set_tests_properties(scenario.expectation_sweep_aerial_park_short PROPERTIES LABELS scenario TIMEOUT 1800)
# Milford et al. 2011's comparison in the aliased park (docs/aliased_park.md): at a matched mean
# recall error of at most 1 m, expectation's best recall must beat no expectation's by 0.02 (the
# smallest lead over seeds 1-3 was 0.043). The sweep records the flight once (~25 s), then 20
# trials replay it (~30 s).
add_test(NAME scenario.expectation_sweep_aerial_park_aliased_short
         COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim>
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/scenarios/ci/aerial_park_aliased_short.yaml
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/expectation_sweep_aliased -DFLOOR=0.99
                 -DTD=0.04:0.0625:0.0025 -DMAX_ERROR_M=1.0 -DMARGIN=0.02
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep_expectation.cmake)
set_tests_properties(scenario.expectation_sweep_aerial_park_aliased_short PROPERTIES LABELS scenario TIMEOUT 900)
# The bounds catch a real regression: aerial_park_short (the cheapest CI scenario whose bounds
# include recall) with T_D doubled, 0.06 -> 0.12, recalls everything and loses precision and
# loop-closure recall (measured 0.36 and 0.37 against bounds 0.95 and 0.5).
add_test(NAME scenario.degraded_slam_aerial_park_short
         COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim>
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/scenarios/ci/aerial_park_short.yaml
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs_degraded/aerial_park_short
                 -DSET=templates.default_threshold=0.12
                 -DFAILS=precision_recall.precision,loop_closure.recall
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/degraded_slam.cmake)
# Not under runs/: scenario.reproduction_doc reads the scenario's own run from there, matched by
# scenario name and seed, and this run has both.
set_tests_properties(scenario.degraded_slam_aerial_park_short PROPERTIES LABELS scenario TIMEOUT 1200)
# Round trips: live runs once (fixture), then each format exported and replayed (docs/datasets.md).
foreach(format live tum euroc kitti folder rosbag)
  if(format STREQUAL "rosbag" AND NOT RATSIM_HAVE_ROSBAG)
    continue()  # built without librosbag-dev (setup.sh installs it)
  endif()
  add_test(NAME roundtrip.${format}
           COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim>
                   -DSCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/data/round_trip_lab.yaml
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs/round_trip -DFORMAT=${format}
                   -DGOLDEN_DIR=${CMAKE_CURRENT_SOURCE_DIR}/golden -DSRC=${PROJECT_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/round_trip.cmake)
  if(format STREQUAL "live")
    set_tests_properties(roundtrip.live PROPERTIES FIXTURES_SETUP round_trip_live)
  else()
    set_tests_properties(roundtrip.${format} PROPERTIES FIXTURES_REQUIRED round_trip_live)
  endif()
  set_tests_properties(roundtrip.${format} PROPERTIES LABELS "scenario;roundtrip" TIMEOUT 900)
endforeach()
