# The pa10cal command line.
add_executable(pa10cal pa10cal.cpp cmd_kinematics.cpp)
target_link_libraries(pa10cal PRIVATE pa10::calib pa10::compensator CLI11::CLI11 pa10::options)
target_compile_definitions(pa10cal PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
