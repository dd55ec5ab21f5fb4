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

include(GNUInstallDirs)
# The shipped robot descriptions and twins, where the programs look for them (calib::shipped_data_dir):
# <build>/share/pa10cal here, <prefix>/share/pa10cal installed.
add_custom_target(pa10_data ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/robots ${CMAKE_BINARY_DIR}/share/pa10cal/robots
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/twins ${CMAKE_BINARY_DIR}/share/pa10cal/twins
  COMMENT "pa10cal: robots/ and twins/ into share/pa10cal")

# One target per top-level folder of the design; public headers under include/pa10/<component>/.
# The rooms and what each may link (docs/architecture.md):
#   firmware_iface <- compensator <- io <- calib          (offline)
#   firmware_iface, compensator <- drivers <- runtime (+ io)   (online: never calib, never vcan)
#   vcan (stand-ins for hardware) and experiments (the embedded default, experiments, report)
#   link both sides; tools/ is the command-line programs only.
add_subdirectory(firmware_iface)
add_subdirectory(compensator)
add_subdirectory(io)
add_subdirectory(calib)
add_subdirectory(drivers)
add_subdirectory(runtime)
add_subdirectory(vcan)
add_subdirectory(experiments)
add_subdirectory(tools)
if(PA10_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The installable package: libraries, headers, programs, data, pa10calConfig.cmake with pa10::
# targets (find_package(pa10cal); tests/install builds a consumer against it).
set(PA10_EXPORTED pa10_options pa10_hot pa10_firmware_iface pa10_compensator pa10_io pa10_urdf pa10_calib pa10_drivers pa10_runtime)
foreach(t IN LISTS PA10_EXPORTED)
  string(REGEX REPLACE "^pa10_" "" _n ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${_n})
endforeach()
install(TARGETS ${PA10_EXPORTED} EXPORT pa10calTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS pa10cal pa10rt pa10-controller-emulator pa10-tracker-emulator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The public API: the libraries above. The stand-ins for hardware (vcan/) and the experiments
# are not installed; neither are their headers.
foreach(_room firmware_iface compensator io calib drivers runtime)
  install(DIRECTORY include/pa10/${_room} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pa10)
endforeach()
install(DIRECTORY robots twins DESTINATION ${CMAKE_INSTALL_DATADIR}/pa10cal)
install(FILES firmware_iface/pa10.dbc DESTINATION ${CMAKE_INSTALL_DATADIR}/pa10cal)
install(EXPORT pa10calTargets NAMESPACE pa10:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pa10cal)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/pa10calConfig.cmake.in ${CMAKE_BINARY_DIR}/pa10calConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pa10cal)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/pa10calConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/pa10calConfig.cmake ${CMAKE_BINARY_DIR}/pa10calConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pa10cal)

if(PA10_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
