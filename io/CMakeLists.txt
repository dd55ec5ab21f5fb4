# The io layer: the file formats (measurement and joint CSV, robot description YAML, calibration
# JSON and its C++ header export) and the learned models' data as a calibration file carries
# them. All that the runtime, the drivers' tools and the emulators link of the offline code.
add_library(pa10_io STATIC src/csv.cpp src/robot_io.cpp src/calibration_file.cpp src/model_data.cpp)
add_library(pa10::io ALIAS pa10_io)
target_include_directories(pa10_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_io PUBLIC pa10::compensator nlohmann_json::nlohmann_json PRIVATE yaml-cpp pa10::options)
