# The command-line programs only: parse the options, wire the libraries, print.

add_executable(pa10cal pa10cal.cpp cmd_kinematics.cpp cmd_calib.cpp cmd_points.cpp cmd_drive.cpp cmd_campaign.cpp cmd_run.cpp
               cmd_embedded.cpp cmd_iso9283.cpp paths.cpp)
target_link_libraries(pa10cal PRIVATE pa10::experiments pa10::runtime pa10::calib pa10::io pa10::compensator pa10::vcan pa10::drivers
                      CLI11::CLI11 pa10::options)

# The real-time loop as its own program (= pa10cal run on SocketCAN): no emulator, no twin, no
# offline calibration (the io layer reads the calibration file).
add_executable(pa10rt pa10rt.cpp cmd_run.cpp paths.cpp)
target_link_libraries(pa10rt PRIVATE pa10::runtime pa10::io pa10::compensator pa10::drivers CLI11::CLI11 pa10::options)

# The programs find the shipped robots and twins in <build>/share/pa10cal: built with them.
add_dependencies(pa10cal pa10_data)
add_dependencies(pa10rt pa10_data)

# `--version` prints the project's version.
target_compile_definitions(pa10cal PRIVATE PA10CAL_VERSION="${PROJECT_VERSION}")
target_compile_definitions(pa10rt PRIVATE PA10CAL_VERSION="${PROJECT_VERSION}")
