# A sweep's `--emit slurm` array run on a real single-node Slurm that the test starts and stops
# itself (label `slurm`, sweep_on_slurm.sh; docs/evaluation.md "Sweeps on Slurm"). It needs
# Debian's slurm-wlm and munge (setup.sh installs them); without them it fails saying so, never
# skips. -DRATSIM_SLURM_TESTS=OFF leaves it out.
option(RATSIM_SLURM_TESTS "Register the sweep test on a private single-node Slurm (needs slurm-wlm, munge)" ON)
if(NOT RATSIM_SLURM_TESTS)
  return()
endif()
find_program(RATSIM_BASH bash REQUIRED)
# Said at configure time as well (the script checks again when it runs, and fails).
foreach(tool munged mungekey slurmctld slurmd sbatch sinfo squeue scancel)
  string(TOUPPER ${tool} var)
  find_program(RATSIM_SLURM_${var} ${tool} PATHS /usr/sbin /sbin)
  if(NOT RATSIM_SLURM_${var})
    message(WARNING "slurm.sweep needs ${tool}: run ./setup.sh (it installs Debian's slurm-wlm and munge) "
                    "or configure with -DRATSIM_SLURM_TESTS=OFF")
  endif()
endforeach()
# 12 s of the round trips' small lab (160x120 RGB-D; 640x480 would take a minute to render):
# its three trials differ (precision 1, 0.91, 0.49) and replay in seconds.
add_test(NAME slurm.sweep
         COMMAND ${RATSIM_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_on_slurm.sh $<TARGET_FILE:ratsim>
                 ${PROJECT_SOURCE_DIR}/tests/scenarios/data/round_trip_lab.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/cluster 12)
# TIMEOUT above the script's own deadline (300 s; it takes ~30 s), so its cleanup runs; what a
# run killed anyway leaves is ended by the next run.
set_tests_properties(slurm.sweep PROPERTIES LABELS slurm TIMEOUT 400)
