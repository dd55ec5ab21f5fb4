# The io layer: the file formats (measurement and joint CSV, robot description YAML, calibration
# JSON and its C++ header export) and the learned models' data as a calibration file carries
# them. All that the runtime, the drivers' tools and the emulators link of the offline code.
# URDF import: urdfdom (Debian liburdfdom-dev), found by path (its CMake package drags in more).
find_path(PA10_URDFDOM_INCLUDE urdf_parser/urdf_parser.h REQUIRED)
find_path(PA10_URDFDOM_HEADERS urdf_model/model.h PATH_SUFFIXES urdfdom_headers REQUIRED)
find_library(PA10_URDFDOM_MODEL urdfdom_model REQUIRED)
find_library(PA10_CONSOLE_BRIDGE console_bridge REQUIRED)
add_library(pa10_io STATIC src/csv.cpp src/robot_io.cpp src/calibration_file.cpp src/model_data.cpp src/urdf_io.cpp src/tool_io.cpp)
add_library(pa10::io ALIAS pa10_io)
target_include_directories(pa10_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_io PUBLIC pa10::compensator nlohmann_json::nlohmann_json PRIVATE yaml-cpp pa10::options
  ${PA10_URDFDOM_MODEL} ${PA10_CONSOLE_BRIDGE})
target_include_directories(pa10_io SYSTEM PRIVATE ${PA10_URDFDOM_INCLUDE} ${PA10_URDFDOM_HEADERS})
