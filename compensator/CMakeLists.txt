# The embedded core: kinematic model, FK/Jacobians, IK, MLP, per-cycle correction.
# Depends on Eigen only; fixed-size, allocation-free in its hot calls.
add_library(pa10_compensator STATIC
  src/parameters.cpp src/robot.cpp src/kinematics.cpp src/ik.cpp src/compensator.cpp src/residual.cpp src/log.cpp src/text.cpp)
# The residual model's kernel loop: -O3 (GCC 12's -O2 vectorises only trivially countable loops).
set_source_files_properties(src/residual.cpp src/ik.cpp src/kinematics.cpp src/compensator.cpp PROPERTIES COMPILE_OPTIONS "-O3")
add_library(pa10::compensator ALIAS pa10_compensator)
target_include_directories(pa10_compensator PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_compensator PUBLIC Eigen3::Eigen PRIVATE pa10::options pa10::hot)
