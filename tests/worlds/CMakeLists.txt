ratsim_unit_test(indoor_worlds_test SOURCES indoor_worlds_test.cpp LIBS ratsim_worlds)

# Outdoor worlds (park, suburb).
ratsim_unit_test(outdoor_worlds_test SOURCES outdoor_worlds_test.cpp LIBS ratsim_worlds)
