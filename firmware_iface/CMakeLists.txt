# Header-only: the servo controller's CAN protocol (frames, scaling, state machine). No I/O.
add_library(pa10_firmware_iface INTERFACE)
add_library(pa10::firmware_iface ALIAS pa10_firmware_iface)
target_include_directories(pa10_firmware_iface INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
