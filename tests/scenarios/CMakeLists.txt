ratsim_unit_test(scenarios_test SOURCES evaluation_test.cpp LIBS ratsim::scenarios)
ratsim_unit_test(scenario_file_test SOURCES scenario_test.cpp LIBS ratsim::scenarios)
