ratsim_unit_test(number_text_test SOURCES number_text_test.cpp LIBS ratsim::text)
