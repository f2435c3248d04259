# ratsim_text: numbers as text, every format ratsim writes in one place (number_text.h). Below
# every other module (it depends on fmt only), so worlds, scenarios and tools share it.
add_library(ratsim_text src/number_text.cpp)
add_library(ratsim::text ALIAS ratsim_text)
target_include_directories(ratsim_text PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(ratsim_text PUBLIC fmt::fmt)
ratsim_target_options(ratsim_text)
