ratsim_unit_test(indoor_worlds_test SOURCES indoor_worlds_test.cpp LIBS ratsim_worlds)

# Outdoor worlds (park, suburb).
ratsim_unit_test(outdoor_worlds_test SOURCES outdoor_worlds_test.cpp LIBS ratsim_worlds)

# The outdoor worlds' tiling helpers (a private header of worlds/, which uses ratsim::text).
ratsim_unit_test(outdoor_assets_test SOURCES outdoor_assets_test.cpp LIBS ratsim_worlds ratsim::text)
target_include_directories(outdoor_assets_test PRIVATE ${PROJECT_SOURCE_DIR}/worlds/src)
