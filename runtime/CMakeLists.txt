# The runtime (include/pa10/runtime/): the arm session and its guard, the real-time loop, the
# campaign, SCHED_FIFO scopes. Links the drivers and the io layer, never the offline
# calibration, an emulator or the digital twin.
add_library(pa10_runtime STATIC src/session.cpp src/program.cpp src/rt_loop.cpp src/campaign.cpp src/realtime.cpp)
add_library(pa10::runtime ALIAS pa10_runtime)
target_include_directories(pa10_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_runtime PUBLIC pa10::drivers pa10::compensator pa10::io PRIVATE pa10::options)
