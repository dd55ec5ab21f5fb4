# The pa10cal command line, and the experiment library its tests link.
# SCHED_FIFO + mlockall for a scope (the campaign, the real-time loop, the timing tests).
add_library(pa10_realtime STATIC realtime.cpp)
target_include_directories(pa10_realtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pa10_realtime PRIVATE pa10::options)

add_library(pa10_experiment STATIC experiment.cpp campaign.cpp embedded.cpp rt_loop.cpp soak.cpp)
target_include_directories(pa10_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pa10_experiment PUBLIC pa10::calib pa10::vcan pa10::drivers pa10_realtime PRIVATE pa10::options)

add_executable(pa10cal pa10cal.cpp cmd_kinematics.cpp cmd_calib.cpp cmd_points.cpp cmd_drive.cpp cmd_campaign.cpp cmd_run.cpp paths.cpp)
target_link_libraries(pa10cal PRIVATE pa10_experiment pa10::calib pa10::compensator pa10::vcan pa10::drivers CLI11::CLI11 pa10::options)
target_compile_definitions(pa10cal PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The real-time loop as its own program (= pa10cal run).
add_executable(pa10rt pa10rt.cpp cmd_run.cpp paths.cpp)
target_link_libraries(pa10rt PRIVATE pa10_experiment pa10::calib pa10::compensator pa10::drivers CLI11::CLI11 pa10::options)
target_compile_definitions(pa10rt PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
