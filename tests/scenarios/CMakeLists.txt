ratsim_unit_test(scenarios_test SOURCES evaluation_test.cpp LIBS ratsim::scenarios)
