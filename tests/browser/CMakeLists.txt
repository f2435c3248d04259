# Headless-browser test of report.html (label `browser`, run_browser_test.cmake). It needs Node.js
# 20 or newer with npm (playwright-core comes from package-lock.json into the build folder) and
# Debian's chromium. Without them the test is still registered and fails saying what is missing,
# so a machine without a browser cannot pass by skipping; -DRATSIM_BROWSER_TESTS=OFF leaves it out.
option(RATSIM_BROWSER_TESTS "Register the headless-browser test of report.html (needs node >= 20, npm, chromium)" ON)
if(NOT RATSIM_BROWSER_TESTS)
  return()
endif()
find_program(NODE node)
find_program(NPM npm)
find_program(CHROMIUM chromium)
set(missing "")
foreach(tool NODE NPM CHROMIUM)
  if(NOT ${tool})
    string(TOLOWER ${tool} name)
    list(APPEND missing ${name})
  endif()
endforeach()
if(NODE)
  # playwright-core declares node >= 20 (Debian 12's own nodejs is 18).
  execute_process(COMMAND ${NODE} --version OUTPUT_VARIABLE node_version OUTPUT_STRIP_TRAILING_WHITESPACE)
  string(REGEX REPLACE "^v" "" node_version "${node_version}")
  if(node_version VERSION_LESS 20)
    list(APPEND missing "node >= 20 (${NODE} is ${node_version})")
  endif()
endif()
if(missing)
  string(REPLACE ";" ", " missing "${missing}")
  set(why "browser.report needs ${missing}: install it (chromium: Debian's package) or configure with -DRATSIM_BROWSER_TESTS=OFF")
  message(WARNING "${why}")
  add_test(NAME browser.report COMMAND ${CMAKE_COMMAND} "-DMISSING=${why}" -P ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.cmake)
else()
  add_test(NAME browser.report
           COMMAND ${CMAKE_COMMAND} -DRATSIM=$<TARGET_FILE:ratsim> -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/runs -DNODE=${NODE} -DNPM=${NPM} -DCHROMIUM=${CHROMIUM}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.cmake)
endif()
set_tests_properties(browser.report PROPERTIES LABELS browser TIMEOUT 600)
