# Stand-ins for hardware: digital twin, controller and tracker emulators, UML/vcan scripts.
add_library(pa10_vcan STATIC src/twin.cpp)
add_library(pa10::vcan ALIAS pa10_vcan)
target_include_directories(pa10_vcan PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(pa10_vcan PUBLIC pa10::compensator PRIVATE yaml-cpp pa10::options)
