# SocketCAN bus, PA10 driver, SMART310 client.
find_package(Boost 1.74 REQUIRED COMPONENTS system)
add_library(pa10_drivers STATIC src/clock.cpp src/can_bus.cpp src/pa10_driver.cpp src/tracker_protocol.cpp src/tracker_client.cpp)
add_library(pa10::drivers ALIAS pa10_drivers)
target_include_directories(pa10_drivers PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_drivers PUBLIC pa10::firmware_iface pa10::compensator Boost::boost Threads::Threads PRIVATE pa10::options)
