# The embedded core: kinematic model, FK/Jacobians, IK, MLP, per-cycle correction.
# Depends on Eigen only; fixed-size, allocation-free in its hot calls.
add_library(pa10_compensator STATIC
  src/parameters.cpp src/robot.cpp src/kinematics.cpp src/ik.cpp src/compensator.cpp src/residual.cpp src/log.cpp)
# The residual model's kernel loop: -O3 (GCC 12's -O2 vectorises only trivially countable loops).
set_source_files_properties(src/residual.cpp src/ik.cpp src/kinematics.cpp src/compensator.cpp PROPERTIES COMPILE_OPTIONS "-O3")
add_library(pa10::compensator ALIAS pa10_compensator)
target_include_directories(pa10_compensator PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(pa10_compensator PUBLIC Eigen3::Eigen PRIVATE pa10::options pa10::hot)

if(PA10_BUILD_BENCHMARKS)
  # Benchmarks are programs that print numbers, not tests.
  add_executable(pa10_bench_kinematics kinematics_benchmark.cpp)
  target_link_libraries(pa10_bench_kinematics PRIVATE pa10::compensator pa10::calib pa10_alloc_hook pa10::hot)
  target_compile_definitions(pa10_bench_kinematics PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(PA10_BUILD_BENCHMARKS AND PA10_BUILD_TESTS)
  find_package(orocos_kdl REQUIRED)
  add_executable(pa10_bench_compensator compensator_benchmark.cpp)
  target_include_directories(pa10_bench_compensator PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(pa10_bench_compensator PRIVATE pa10::compensator pa10::calib pa10::vcan pa10_alloc_hook
    ${orocos_kdl_LIBRARIES})
  target_compile_definitions(pa10_bench_compensator PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
