cmake_minimum_required(VERSION 3.25)
project(pa10cal VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PA10_WERROR "Treat warnings as errors (CI turns this on)" OFF)
set(PA10_SANITIZE "" CACHE STRING "Sanitizers: '', 'address;undefined', 'address', 'undefined' or 'thread'")
option(PA10_BUILD_TESTS "Build the Catch2 tests" ON)
option(PA10_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(PA10_NATIVE "Compile the hot code with -march=native (never the KDL peer)" OFF)

include(cmake/Pa10Options.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# A counting global allocation hook (tests and benchmarks link it; never the product).
add_library(pa10_alloc_hook STATIC tests/alloc_hook.cpp)
target_include_directories(pa10_alloc_hook PUBLIC ${PROJECT_SOURCE_DIR}/tests)
# Built with the project's flags, sanitizers included: the hook replaces nothing under ASan/TSan.
target_link_libraries(pa10_alloc_hook PRIVATE pa10::options)

# One target per top-level folder of the design; public headers under include/pa10/<component>/.
add_subdirectory(firmware_iface)
add_subdirectory(compensator)
add_subdirectory(calib)
add_subdirectory(drivers)
add_subdirectory(vcan)
add_subdirectory(tools)

if(PA10_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
