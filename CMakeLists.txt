cmake_minimum_required(VERSION 3.22)
project(ratsim VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: users run long replays and sweeps.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(RATSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RATSIM_TSAN "Build with ThreadSanitizer (tests labelled tsan)" OFF)
option(RATSIM_WERROR "Treat warnings as errors" OFF)
option(RATSIM_BUILD_TESTS "Build the Google Test suite" ON)
option(RATSIM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(RATSIM_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang only; ctest -L fuzz)" OFF)
option(RATSIM_PYTHON "Build the Python module ratsim (python/, needs pybind11-dev)" ON)
option(RATSIM_ROSBAG "The rosbag dataset format where librosbag-dev is found" ON)

# The runtimes of ASan and TSan cannot share one process.
if(RATSIM_SANITIZE AND RATSIM_TSAN)
  message(FATAL_ERROR "RATSIM_SANITIZE and RATSIM_TSAN cannot both be ON; use two build folders")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(RatsimWarnings)

if(RATSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RATSIM_FUZZ=ON needs clang (libFuzzer is part of clang), but the C++ "
                        "compiler is ${CMAKE_CXX_COMPILER_ID}: configure a fresh build folder with "
                        "-DCMAKE_CXX_COMPILER=clang++ (see .ci/fuzz.sh)")
  endif()
  # Every library a harness links gets coverage feedback and the sanitizers' checks, so a fault
  # deep in a loader is caught where it happens.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The Python module is a shared object that links the static libraries: their code must be
# position independent (Debian's default PIE code is not enough for a shared object). Not in
# sanitizer or fuzz builds: a plain python cannot load a module built with their runtimes.
if(RATSIM_PYTHON AND (RATSIM_SANITIZE OR RATSIM_TSAN OR RATSIM_FUZZ))
  message(STATUS "ratsim Python module: not built with sanitizers or fuzzing (RATSIM_PYTHON ignored)")
  set(RATSIM_PYTHON OFF)
endif()
if(RATSIM_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
include(FindRatsimMujoco)

add_subdirectory(text)
add_subdirectory(slam)
add_subdirectory(sim)
add_subdirectory(worlds)
add_subdirectory(scenarios)
add_subdirectory(tools)

# Always on, so `ctest -L benchmark` works in a build without the unit tests too.
enable_testing()
if(RATSIM_PYTHON)
  add_subdirectory(python)  # after enable_testing(): it adds the `python` tests
endif()
if(RATSIM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  include(RatsimTesting)
  add_subdirectory(tests)
endif()
if(RATSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(RATSIM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
