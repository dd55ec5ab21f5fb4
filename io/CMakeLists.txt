# The io layer: the file formats (measurement and joint CSV, robot description YAML, calibration
# JSON and its C++ header export) and the learned models' data as a calibration file carries
# them. All that the runtime, the drivers' tools and the emulators link of the offline code.
add_library(pa10_io STATIC src/csv.cpp src/import.cpp src/robot_program.cpp src/program_text.cpp src/program_urscript.cpp src/program_rapid.cpp src/program_krl.cpp src/program_inform.cpp src/program_csv.cpp src/robot_io.cpp src/calibration_file.cpp src/model_data.cpp src/tool_io.cpp src/text_file.cpp)
add_library(pa10::io ALIAS pa10_io)
target_include_directories(pa10_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_io PUBLIC pa10::compensator nlohmann_json::nlohmann_json PRIVATE yaml-cpp pa10::options)

# URDF import (include/pa10/io/urdf_io.hpp) in a library of its own, pa10::urdf: what runs online
# (pa10rt, the runtime, the drivers) never links urdfdom. urdfdom through its CMake package
# (Debian liburdfdom-dev: urdfdom::urdfdom_model), so that the installed package finds it too.
# tinyxml2 (Debian libtinyxml2-dev) reads the joints' parents and children first: urdfdom leaks
# the tree it built when it refuses one with a loop (urdf_io.cpp).
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
add_library(pa10_urdf STATIC src/urdf_io.cpp)
add_library(pa10::urdf ALIAS pa10_urdf)
target_include_directories(pa10_urdf PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_urdf PUBLIC pa10::io PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2 pa10::options)
