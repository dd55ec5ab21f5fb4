# The command-line programs, the runtime library that moves the arm, and the experiment library.

# The runtime (include/pa10/runtime/): the arm session and its guard, the real-time loop, the
# campaign, SCHED_FIFO scopes. Links the drivers, never an emulator or the digital twin.
add_library(pa10_runtime STATIC runtime/session.cpp runtime/program.cpp runtime/rt_loop.cpp runtime/campaign.cpp runtime/realtime.cpp)
add_library(pa10::runtime ALIAS pa10_runtime)
target_include_directories(pa10_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_runtime PUBLIC pa10::drivers pa10::compensator pa10::calib PRIVATE pa10::options)

# pa10cal's embedded default, the experiments, the soak (these link the emulators and the twin).
add_library(pa10_experiment STATIC experiment.cpp report.cpp embedded.cpp soak.cpp)
target_include_directories(pa10_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pa10_experiment PUBLIC pa10::runtime pa10::calib pa10::vcan pa10::drivers CLI11::CLI11 PRIVATE pa10::options)

add_executable(pa10cal pa10cal.cpp cmd_kinematics.cpp cmd_calib.cpp cmd_points.cpp cmd_drive.cpp cmd_campaign.cpp cmd_run.cpp
               cmd_embedded.cpp cmd_iso9283.cpp paths.cpp)
target_link_libraries(pa10cal PRIVATE pa10_experiment pa10::runtime pa10::calib pa10::compensator pa10::vcan pa10::drivers CLI11::CLI11 pa10::options)

# The real-time loop as its own program (= pa10cal run on SocketCAN): no emulator, no twin.
add_executable(pa10rt pa10rt.cpp cmd_run.cpp paths.cpp)
target_link_libraries(pa10rt PRIVATE pa10::runtime pa10::calib pa10::compensator pa10::drivers CLI11::CLI11 pa10::options)

# The programs find the shipped robots and twins in <build>/share/pa10cal: built with them.
add_dependencies(pa10cal pa10_data)
add_dependencies(pa10rt pa10_data)
