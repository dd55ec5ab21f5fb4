# The command-line programs only: parse the options, wire the libraries, print.
# common/: what pa10cal and pa10rt share (the online rooms only); commands/: pa10cal's
# subcommands, one file each, listed with their help group in pa10cal.cpp.

file(GLOB PA10CAL_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
set(PA10_TOOLS_COMMON common/cli.cpp common/run_command.cpp)

add_executable(pa10cal pa10cal.cpp ${PA10CAL_COMMANDS} ${PA10_TOOLS_COMMON})
target_link_libraries(pa10cal PRIVATE pa10::experiments pa10::runtime pa10::calib pa10::io pa10::urdf pa10::compensator pa10::vcan pa10::drivers
                      CLI11::CLI11 pa10::options)

# Thirty files include CLI11 (header-only, ~5 s of the compiler's time each): compiled once.
target_precompile_headers(pa10cal PRIVATE <CLI/CLI.hpp> <Eigen/Dense>)

# The real-time loop as its own program (= pa10cal run on SocketCAN): no emulator, no twin, no
# offline calibration (the io layer reads the calibration file).
add_executable(pa10rt pa10rt.cpp ${PA10_TOOLS_COMMON})
target_link_libraries(pa10rt PRIVATE pa10::runtime pa10::io pa10::compensator pa10::drivers CLI11::CLI11 pa10::options)

# The programs find the shipped robots and twins in <build>/share/pa10cal: built with them.
add_dependencies(pa10cal pa10_data)
add_dependencies(pa10rt pa10_data)

# `--version` prints the project's version.
target_compile_definitions(pa10cal PRIVATE PA10CAL_VERSION="${PROJECT_VERSION}")
target_compile_definitions(pa10rt PRIVATE PA10CAL_VERSION="${PROJECT_VERSION}")
