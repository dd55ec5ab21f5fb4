find_package(Catch2 2.13 REQUIRED)
find_package(orocos_kdl REQUIRED)
include(Catch)

# Tests by room (tests/<room>/, the room they test: compensator, io, calib, experiments, drivers,
# runtime; cli/ and vcan/ the programs and the guest kernel); the helpers they share sit here.
include_directories(${CMAKE_CURRENT_SOURCE_DIR})

add_library(pa10_catch_main STATIC catch_main.cpp)
target_link_libraries(pa10_catch_main PUBLIC Catch2::Catch2)

# Unit tests: one executable, every TEST_CASE registered with CTest.
add_executable(pa10_unit_tests
  io/test_robot_io.cpp io/test_csv.cpp io/test_import.cpp compensator/test_kinematics.cpp compensator/test_ik.cpp calib/test_observability.cpp calib/test_iso9283.cpp)
target_link_libraries(pa10_unit_tests PRIVATE pa10_catch_main pa10::calib pa10::compensator pa10::options)
target_compile_definitions(pa10_unit_tests PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PA10_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# Every test runs with "-w NoTests": a test whose name CTest mangled (a ";" splits it) fails
# instead of silently running nothing.
catch_discover_tests(pa10_unit_tests TEST_PREFIX "unit: " EXTRA_ARGS -w NoTests)

# Calibration chain (twin, identification, file, experiment, real data).
add_executable(pa10_calib_tests calib/test_calibration.cpp calib/test_any_arm.cpp calib/test_measurements.cpp calib/test_drift.cpp calib/test_wobble.cpp
  calib/test_validation.cpp calib/test_program_filter.cpp)
target_link_libraries(pa10_calib_tests PRIVATE pa10_catch_main pa10::experiments pa10::calib pa10::urdf pa10::vcan)
target_compile_definitions(pa10_calib_tests PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PA10_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
catch_discover_tests(pa10_calib_tests TEST_PREFIX "calib: " EXTRA_ARGS -w NoTests)

# CAN protocol, and the driver against the controller emulator in lockstep on simulated time at
# the 2 ms cycle (deterministic: no wall clock, no repeats).
# Accuracy on real data and across twin seeds (issue 12): seconds of fitting, not sanitized.
add_executable(pa10_accuracy_tests experiments/test_accuracy.cpp experiments/test_validation_accuracy.cpp)
target_link_libraries(pa10_accuracy_tests PRIVATE pa10_catch_main pa10::experiments pa10::calib pa10::vcan)
target_compile_definitions(pa10_accuracy_tests PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PA10_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
catch_discover_tests(pa10_accuracy_tests TEST_PREFIX "accuracy: " EXTRA_ARGS -w NoTests)

add_executable(pa10_can_tests drivers/test_can.cpp)
target_link_libraries(pa10_can_tests PRIVATE pa10_catch_main pa10::drivers pa10::vcan pa10::firmware_iface)
catch_discover_tests(pa10_can_tests TEST_PREFIX "can: " EXTRA_ARGS -w NoTests)

# SMART310 client and emulator over loopback TCP and a pty.
add_executable(pa10_tracker_tests drivers/test_tracker.cpp)
target_link_libraries(pa10_tracker_tests PRIVATE pa10_catch_main pa10::drivers pa10::vcan)
catch_discover_tests(pa10_tracker_tests TEST_PREFIX "tracker: " EXTRA_ARGS -w NoTests)

# Campaign on the embedded arm in simulated time (127.0.0.1 TCP tracker): deterministic.
add_executable(pa10_campaign_tests runtime/test_campaign.cpp runtime/test_simulated_arm.cpp)
target_link_libraries(pa10_campaign_tests PRIVATE pa10_catch_main pa10::experiments pa10::runtime pa10::vcan)
target_compile_definitions(pa10_campaign_tests PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
catch_discover_tests(pa10_campaign_tests TEST_PREFIX "campaign: " EXTRA_ARGS -w NoTests)

# FK cross-check against KDL (an implementation nobody here wrote).
add_executable(pa10_kdl_tests compensator/test_kdl.cpp)
target_include_directories(pa10_kdl_tests PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(pa10_kdl_tests PRIVATE pa10_catch_main pa10::calib pa10::compensator ${orocos_kdl_LIBRARIES})
target_compile_definitions(pa10_kdl_tests PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
catch_discover_tests(pa10_kdl_tests TEST_PREFIX "kdl: " EXTRA_ARGS -w NoTests)

# Allocation tests: a counting global operator new/malloc hook, Eigen's malloc check on,
# NDEBUG off (so Eigen's check is active whatever the build type).
add_executable(pa10_alloc_tests compensator/test_allocations.cpp)
target_compile_options(pa10_alloc_tests PRIVATE -UNDEBUG)
target_compile_definitions(pa10_alloc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(pa10_alloc_tests PRIVATE pa10_catch_main pa10_alloc_hook pa10::calib pa10::compensator)
catch_discover_tests(pa10_alloc_tests TEST_PREFIX "alloc: " EXTRA_ARGS -w NoTests)

# A Method II calibration made at build time with the CLI (points -> ik -> simulate -> calibrate ->
# export-header): the compensator tests load it from JSON and compile it in.
# PA10_REUSE_GENERATED_DIR names a build's tests/generated and PA10_REUSE_PA10CAL its pa10cal:
# a sanitizer build (scripts/test-sanitizers.sh) takes the release build's calibration and CLI
# instead of building the whole CLI a second time to train the same network (4 min a build).
set(PA10_REUSE_GENERATED_DIR "" CACHE PATH "reuse another build's tests/generated (calibration files)")
set(PA10_REUSE_PA10CAL "" CACHE FILEPATH "reuse another build's pa10cal executable in the tests")
if(PA10_REUSE_GENERATED_DIR)
  foreach(f calibration_nn.json calibration_residual.json compiled_calibration.hpp)
    if(NOT EXISTS "${PA10_REUSE_GENERATED_DIR}/${f}")
      message(FATAL_ERROR "PA10_REUSE_GENERATED_DIR=${PA10_REUSE_GENERATED_DIR} has no ${f}: "
        "build the release tests first (scripts/test.sh) or leave the option empty")
    endif()
  endforeach()
  if(NOT PA10_REUSE_PA10CAL OR NOT EXISTS "${PA10_REUSE_PA10CAL}")
    message(FATAL_ERROR "PA10_REUSE_GENERATED_DIR needs PA10_REUSE_PA10CAL, an existing pa10cal "
      "(got '${PA10_REUSE_PA10CAL}')")
  endif()
  set(PA10_GEN ${PA10_REUSE_GENERATED_DIR})
  set(PA10_TEST_PA10CAL ${PA10_REUSE_PA10CAL})
  add_custom_target(pa10_generated_calibration)
else()
  set(PA10_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
  set(PA10_TEST_PA10CAL $<TARGET_FILE:pa10cal>)
  add_custom_command(
    OUTPUT ${PA10_GEN}/calibration_nn.json ${PA10_GEN}/compiled_calibration.hpp ${PA10_GEN}/calibration_residual.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PA10_GEN}
    COMMAND $<TARGET_FILE:pa10cal> points --set grid --out ${PA10_GEN}/grid.csv
    COMMAND $<TARGET_FILE:pa10cal> ik --targets ${PA10_GEN}/grid.csv --out ${PA10_GEN}/grid_q.csv
    COMMAND $<TARGET_FILE:pa10cal> simulate --joints ${PA10_GEN}/grid_q.csv --out ${PA10_GEN}/grid_m.csv
    COMMAND $<TARGET_FILE:pa10cal> calibrate --method nn --measurements ${PA10_GEN}/grid_m.csv
            --out ${PA10_GEN}/calibration_nn.json > ${PA10_GEN}/calibrate.log 2>&1
    COMMAND $<TARGET_FILE:pa10cal> export-header --calibration ${PA10_GEN}/calibration_nn.json
            --out ${PA10_GEN}/compiled_calibration.hpp
    COMMAND $<TARGET_FILE:pa10cal> calibrate --method residual --measurements ${PA10_GEN}/grid_m.csv
            --out ${PA10_GEN}/calibration_residual.json > ${PA10_GEN}/calibrate_residual.log 2>&1
    DEPENDS pa10cal ${PROJECT_SOURCE_DIR}/twins/default.yaml ${PROJECT_SOURCE_DIR}/robots/pa10-7c.yaml
    COMMENT "pa10cal: generating a Method II calibration for the compensator tests"
    VERBATIM)
  add_custom_target(pa10_generated_calibration DEPENDS ${PA10_GEN}/compiled_calibration.hpp)
endif()

add_executable(pa10_compensator_tests compensator/test_compensator.cpp)
add_dependencies(pa10_compensator_tests pa10_generated_calibration)
if(NOT PA10_REUSE_GENERATED_DIR)
  add_dependencies(pa10_compensator_tests pa10cal)
endif()
target_compile_options(pa10_compensator_tests PRIVATE -UNDEBUG)
target_compile_definitions(pa10_compensator_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC
  PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PA10_GENERATED_CALIBRATION="${PA10_GEN}/calibration_nn.json"
  PA10_GENERATED_RESIDUAL="${PA10_GEN}/calibration_residual.json"
  PA10_COMPILED_HEADER="${PA10_GEN}/compiled_calibration.hpp"
  PA10CAL_EXE="${PA10_TEST_PA10CAL}")
target_link_libraries(pa10_compensator_tests PRIVATE pa10_catch_main pa10_alloc_hook pa10::calib pa10::compensator)
catch_discover_tests(pa10_compensator_tests TEST_PREFIX "compensator: " EXTRA_ARGS -w NoTests)

# The real-time loop over the embedded emulators (uses the generated calibration).
add_executable(pa10_rt_tests runtime/test_rt_loop.cpp)
add_dependencies(pa10_rt_tests pa10_generated_calibration)
target_link_libraries(pa10_rt_tests PRIVATE pa10_catch_main pa10_alloc_hook pa10::experiments pa10::runtime pa10::vcan)
target_compile_definitions(pa10_rt_tests PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PA10_GENERATED_CALIBRATION="${PA10_GEN}/calibration_nn.json"
  PA10_GENERATED_RESIDUAL="${PA10_GEN}/calibration_residual.json")
# On the embedded arm in simulated time (deterministic); the enforce-policy case uses the wall clock
# but only refuses to start.
catch_discover_tests(pa10_rt_tests TEST_PREFIX "rt: " EXTRA_ARGS -w NoTests)

# Integration over a real vcan0: natively if the kernel has CAN, else inside user-mode Linux, else
# (where UML cannot boot) inside QEMU with Debian's own kernel (vcan/scripts/run-with-vcan.sh).
add_executable(pa10_capture_check capture_check.cpp)
target_link_libraries(pa10_capture_check PRIVATE pa10::firmware_iface pa10::compensator pa10::vcan)
# On by default (CI runs it). In a guest kernel the bus cycle is 20 ms (the soak 5 ms) and a
# scenario the machine measurably stalled is repeated (docs/can-protocol.md, "Cycle time in a
# guest kernel").
option(PA10_VCAN_TESTS "Register the vcan integration tests (boots a guest kernel without kernel CAN)" ON)
if(PA10_VCAN_TESTS)
set(PA10_VCAN_TEST "vcan: driver, emulators, campaign and fault soak as processes over vcan0 (in a guest kernel if needed)")
add_test(NAME "${PA10_VCAN_TEST}"
  COMMAND ${PROJECT_SOURCE_DIR}/vcan/scripts/run-with-vcan.sh
          "${PROJECT_SOURCE_DIR}/tests/vcan/run_vcan_tests.sh ${CMAKE_BINARY_DIR}")
set_tests_properties("${PA10_VCAN_TEST}" PROPERTIES TIMEOUT 2400 LABELS vcan SKIP_RETURN_CODE 77)
# Where it will run in the QEMU guest (no CAN in this kernel, QEMU and the guest kernel here) the
# guest's clock is its instruction counter: the tests beside it cannot fake a fault in it
# (docs/can-protocol.md), so the longest test starts first and runs beside the others. Natively
# or under user-mode Linux the bus timing is the host's: there it runs alone.
find_program(PA10_QEMU qemu-system-x86_64)
execute_process(COMMAND sh -c "ip link show vcan0 >/dev/null 2>&1 || modprobe -n vcan >/dev/null 2>&1" RESULT_VARIABLE PA10_NO_NATIVE_CAN)
if(PA10_QEMU AND PA10_NO_NATIVE_CAN AND EXISTS "/var/cache/pa10cal/guest-kernel")
  set_tests_properties("${PA10_VCAN_TEST}" PROPERTIES COST 100000)
else()
  set_tests_properties("${PA10_VCAN_TEST}" PROPERTIES RUN_SERIAL TRUE)
endif()
endif()

# libFuzzer runs of every input the programs read (clang, address + undefined), bounded in time:
# the tracker's TCP packets and serial lines, the CAN frames the driver receives, the CSV readers
# (measurements, joints, targets, Cartesian programs, controller logs), the robot programs
# (URScript, RAPID, KRL, CSV), the calibration JSON, the robot and twin YAML.
set(PA10_FUZZ_SECONDS 25 CACHE STRING "Seconds per fuzzer in the test run (the longer runs: docs/fuzzing.md)")
foreach(fz fuzz_tcp_packets fuzz_serial_lines fuzz_can_frames fuzz_csv_readers fuzz_robot_programs fuzz_calibration_json fuzz_yaml_loaders fuzz_urdf_import)
  add_test(NAME "fuzz: ${fz} (${PA10_FUZZ_SECONDS} s)"
    COMMAND ${PROJECT_SOURCE_DIR}/fuzz/run_fuzzers.sh ${fz} ${PA10_FUZZ_SECONDS} ${CMAKE_BINARY_DIR}/fuzz)
  set_tests_properties("fuzz: ${fz} (${PA10_FUZZ_SECONDS} s)" PROPERTIES TIMEOUT 600 LABELS fuzz COST 1000)
endforeach()

# The DBC file against the C++ decoder: frames at every field boundary plus random ones, and a
# capture recorded on a real vcan0, decoded by python3-canmatrix from firmware_iface/pa10.dbc.
add_executable(pa10_frame_decode dbc/frame_decode.cpp)
target_include_directories(pa10_frame_decode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pa10_frame_decode PRIVATE pa10::firmware_iface pa10::options)
add_test(NAME "dbc: canmatrix decodes generated and captured frames as the C++ decoder does"
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dbc/run_crosscheck.sh $<TARGET_FILE:pa10_frame_decode>
          ${PROJECT_SOURCE_DIR}/firmware_iface/pa10.dbc ${CMAKE_CURRENT_SOURCE_DIR}/data/vcan_capture.log)

# pa10cal select-points --candidates on the real Motoman poses (rows verbatim, seeded, errors named).
add_test(NAME "cli: select-points chooses among candidate poses, campaign --joints measures them"
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/select_points.sh $<TARGET_FILE:pa10cal> ${PROJECT_SOURCE_DIR}
          ${PROJECT_SOURCE_DIR}/data)
set_tests_properties("cli: select-points chooses among candidate poses, campaign --joints measures them" PROPERTIES TIMEOUT 120)

# The 1000-fault soak on the embedded arm in simulated time: >= 300 points, 0 lost, 0 twice,
# spontaneous stops <= 5 %, fault -> hold <= 3 cycles from the bus capture; deterministic per seed.
add_test(NAME "soak: 1000 faults on the simulated arm, every point once, fault to hold within 3 cycles, reproducible"
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/soak_sim.sh $<TARGET_FILE:pa10cal> $<TARGET_FILE:pa10_capture_check>)
set_tests_properties("soak: 1000 faults on the simulated arm, every point once, fault to hold within 3 cycles, reproducible" PROPERTIES TIMEOUT 300)

# The installed package: cmake --install into a temporary prefix, a consumer project with
# find_package(pa10cal) built and run against it, the installed pa10cal finding its data.
add_test(NAME "install: find_package(pa10cal) consumer builds and runs, installed programs use the installed data"
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.sh ${CMAKE_BINARY_DIR})
set_tests_properties("install: find_package(pa10cal) consumer builds and runs, installed programs use the installed data" PROPERTIES TIMEOUT 300)

# export-urdf against urdfdom (check_urdf) and ROS's kdl_parser (Debian liburdfdom-tools, libkdl-parser-dev).
# (The library and header directly: kdl_parser's CMake package pulls in ROS 2's ament machinery.)
find_path(PA10_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp REQUIRED)
find_library(PA10_KDL_PARSER_LIB kdl_parser REQUIRED)
add_executable(pa10_urdf_tests io/test_urdf.cpp)
target_include_directories(pa10_urdf_tests PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${PA10_KDL_PARSER_INCLUDE})
target_link_libraries(pa10_urdf_tests PRIVATE pa10_catch_main pa10::calib pa10::vcan ${PA10_KDL_PARSER_LIB} ${orocos_kdl_LIBRARIES})
target_compile_definitions(pa10_urdf_tests PRIVATE PA10_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
catch_discover_tests(pa10_urdf_tests TEST_PREFIX "urdf: " EXTRA_ARGS -w NoTests)
add_test(NAME "cli: the report page renders in headless Chromium, every image loads, headline and tables present"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_page.sh $<TARGET_FILE:pa10cal>)
set_tests_properties("cli: the report page renders in headless Chromium, every image loads, headline and tables present"
  PROPERTIES TIMEOUT 300)
add_test(NAME "cli: calibrate auto prints and stores the CV table, predict sigma and coverage, correct coverage, errors named"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/accuracy_cli.sh $<TARGET_FILE:pa10cal> ${PA10_GEN})
set_tests_properties("cli: calibrate auto prints and stores the CV table, predict sigma and coverage, correct coverage, errors named"
  PROPERTIES TIMEOUT 300)
add_test(NAME "cli: export-urdf writes a URDF check_urdf accepts, names bad input"
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/export_urdf.sh $<TARGET_FILE:pa10cal> ${PA10_GEN}/calibration_nn.json)
set_tests_properties("cli: export-urdf writes a URDF check_urdf accepts, names bad input" PROPERTIES TIMEOUT 60)
add_test(NAME "cli: iso9283 plan, campaign and report on the twin, AP down 10x with compensation, RP within 10 %, errors named"
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/iso9283_cli.sh $<TARGET_FILE:pa10cal> ${PA10_GEN}/calibration_residual.json)
set_tests_properties("cli: iso9283 plan, campaign and report on the twin, AP down 10x with compensation, RP within 10 %, errors named"
  PROPERTIES TIMEOUT 300)

add_test(NAME "cli: demo --robot robots/ur5e.yaml runs the whole pipeline on a 6-axis twin, the report names the arm"
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/demo_any_arm.sh $<TARGET_FILE:pa10cal> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: demo --robot robots/ur5e.yaml runs the whole pipeline on a 6-axis twin, the report names the arm"
  PROPERTIES TIMEOUT 600)
add_test(NAME "cli: calibrate names metres under x_mm, degrees under q_rad and a reflector on the last axis with file and column"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/input_checks.sh $<TARGET_FILE:pa10cal> ${PA10_GEN} ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: calibrate names metres under x_mm, degrees under q_rad and a reflector on the last axis with file and column"
  PROPERTIES TIMEOUT 120)
add_test(NAME "cli: import of a controller log and a tracker export gives the measurements back row for row, by name and by order"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/import_cli.sh $<TARGET_FILE:pa10cal> ${PA10_GEN})
set_tests_properties("cli: import of a controller log and a tracker export gives the measurements back row for row, by name and by order"
  PROPERTIES TIMEOUT 120)
add_test(NAME "cli: a public URDF (Panda) runs the demo with a chosen posture and box, correct gives status 0 on its grid, bad postures and xacro are named"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/urdf_arm.sh $<TARGET_FILE:pa10cal> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: a public URDF (Panda) runs the demo with a chosen posture and box, correct gives status 0 on its grid, bad postures and xacro are named"
  PROPERTIES TIMEOUT 600)
add_test(NAME "cli: filter rewrites the sample URScript program's targets only, names the computed one, never overwrites the input"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/filter_cli.sh $<TARGET_FILE:pa10cal> ${PROJECT_SOURCE_DIR})
add_test(NAME "cli: calibrate --tool keeps the tool file in the calibration, filter then needs no --tool and gives what --tool FILE gives"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/calibrate_tool.sh $<TARGET_FILE:pa10cal> ${PROJECT_SOURCE_DIR})
add_test(NAME "cli: plan writes a campaign's stops as KRL, URScript, RAPID and CSV programs, and the twin's measurements import back"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/plan_cli.sh $<TARGET_FILE:pa10cal> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: filter rewrites the sample URScript program's targets only, names the computed one, never overwrites the input"
  PROPERTIES TIMEOUT 300)
add_test(NAME "cli: docs/own-arm.md's worked example runs as written: a URDF and two exported files to a calibration and corrected joints"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/own_arm_example.sh $<TARGET_FILE:pa10cal> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: docs/own-arm.md's worked example runs as written: a URDF and two exported files to a calibration and corrected joints"
  PROPERTIES TIMEOUT 300)

# The rooms: the runtime, the drivers and pa10rt link the io layer, never calib, vcan or the
# experiments (read from the CMake targets by cmake --graphviz; docs/architecture.md).
add_test(NAME "architecture: the online rooms link the io layer, not the offline calibration or a stand-in"
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/architecture.sh check)
set_tests_properties("architecture: the online rooms link the io layer, not the offline calibration or a stand-in" PROPERTIES TIMEOUT 120)

add_test(NAME "cli: --version, the help grouped (measure, calibrate, compensate, analyse, hardware), --quiet before or after the subcommand, a bad enum name refused by its table"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/help_version.sh $<TARGET_FILE:pa10cal> $<TARGET_FILE:pa10rt> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: --version, the help grouped (measure, calibrate, compensate, analyse, hardware), --quiet before or after the subcommand, a bad enum name refused by its table"
  PROPERTIES TIMEOUT 120)
add_test(NAME "architecture: the include check refuses an upward include (a room's source or header, a benchmark in a room, pa10rt)"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/architecture_includes.sh ${PROJECT_SOURCE_DIR})
set_tests_properties("architecture: the include check refuses an upward include (a room's source or header, a benchmark in a room, pa10rt)"
  PROPERTIES TIMEOUT 60)

add_test(NAME "cli: validate a calibration on a re-stationed campaign, name a joint whose zero moved, restation it for predict and correct"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/validate_cli.sh $<TARGET_FILE:pa10cal> ${PA10_GEN})
set_tests_properties("cli: validate a calibration on a re-stationed campaign, name a joint whose zero moved, restation it for predict and correct"
  PROPERTIES TIMEOUT 300)

# The executables each sanitizer build runs (scripts/test-sanitizers.sh), one target each: CMake's
# Makefiles build the goals of one `cmake --build --target a b c` one after the other (.NOTPARALLEL),
# so every goal's last compile and link ran on one core; one goal builds them all in parallel.
add_custom_target(pa10_asan_test_set)
add_dependencies(pa10_asan_test_set pa10_unit_tests pa10_calib_tests pa10_compensator_tests pa10_kdl_tests
  pa10_tracker_tests pa10_rt_tests pa10_can_tests pa10_campaign_tests)
add_custom_target(pa10_tsan_test_set)
add_dependencies(pa10_tsan_test_set pa10_tracker_tests pa10_rt_tests pa10_campaign_tests pa10_can_tests)
