# Benchmarks: programs that print numbers (median, p99, max, allocations), not tests. They sit
# above every room (they time the core against its peers, with the twin's data), so they live
# here and not in a room's folder: no room includes a room above it (scripts/architecture.sh).
add_executable(pa10_bench_kinematics kinematics_benchmark.cpp)
target_link_libraries(pa10_bench_kinematics PRIVATE pa10::compensator pa10::calib pa10_alloc_hook pa10::hot)
target_compile_definitions(pa10_bench_kinematics PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(pa10_bench_calibration calibration_benchmark.cpp)
target_link_libraries(pa10_bench_calibration PRIVATE pa10::calib pa10::vcan)
target_compile_definitions(pa10_bench_calibration PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(pa10_bench_tracker tracker_benchmark.cpp)
target_link_libraries(pa10_bench_tracker PRIVATE pa10::drivers pa10::vcan)

if(PA10_BUILD_TESTS)
  find_package(orocos_kdl REQUIRED)
  add_executable(pa10_bench_compensator compensator_benchmark.cpp)
  target_include_directories(pa10_bench_compensator PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(pa10_bench_compensator PRIVATE pa10::compensator pa10::calib pa10::vcan pa10_alloc_hook
    ${orocos_kdl_LIBRARIES})
  target_compile_definitions(pa10_bench_compensator PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

add_executable(pa10_bench_scaling scaling_benchmark.cpp)
target_link_libraries(pa10_bench_scaling PRIVATE pa10::calib pa10::vcan)
target_compile_definitions(pa10_bench_scaling PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
