# Headless-browser test of report.html (label `browser`, run_browser_test.cmake). It needs Node.js
# 20 or newer with npm (playwright-core comes from package-lock.json into the build folder) and
# Debian's chromium. Without them the test is still registered and fails saying what is missing,
# so a machine without a browser cannot pass by skipping; -DRATSIM_BROWSER_TESTS=OFF leaves it out.
option(RATSIM_BROWSER_TESTS "Register the headless-browser test of report.html (needs node >= 20, npm, chromium)" ON)
if(NOT RATSIM_BROWSER_TESTS)
  return()
endif()
include(${PROJECT_SOURCE_DIR}/cmake/RatsimNodeTest.cmake)
# playwright-core declares node >= 20 (Debian 12's own nodejs is 18).
ratsim_node_test(browser.report SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.cmake NODE_MIN 20
                 PROGRAMS chromium LABELS browser TIMEOUT 600
                 HINT "install it (chromium: Debian's package) or configure with -DRATSIM_BROWSER_TESTS=OFF")
