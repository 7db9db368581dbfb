find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(omniloc_tests
  geometry/angle_test.cpp
  geometry/small_angle_test.cpp
  geometry/pose2_test.cpp
  platform/platform_test.cpp
  kinematics/kinematic_solver_test.cpp
  kinematics/inverse_kinematics_test.cpp
  kinematics/steering_direction_cache_test.cpp
  kinematics/wheel_admissibility_test.cpp
  odometry/pose_propagation_test.cpp
  odometry/odometry_model_test.cpp
  odometry/dead_reckoning_test.cpp
  odometry/twist_odometry_model_test.cpp
  filters/ekf_update_test.cpp
  filters/small_ldlt_test.cpp
  filters/absolute_filter_test.cpp
  sensors/gyro_test.cpp
  sensors/tracker_calibration_test.cpp
  sensors/yaw_rate_magnitude_test.cpp
  sensors/range_bearing_model_test.cpp
  filters/point_in_sensor_test.cpp
  estimator/estimator_test.cpp
  estimator/realistic_truth_test.cpp
  estimator/landmark_initialisation_test.cpp
  estimator/twist_landmark_estimator_test.cpp
  estimator/stereo_estimator_test.cpp
  calibration/calibration_test.cpp
  calibration/twist_landmark_calibration_test.cpp
  sim/simulator_test.cpp
  sim/odometry_statistics_test.cpp
  sim/realistic_truth_terms_test.cpp
  eval/trajectory_metrics_test.cpp
  io/csv_test.cpp
  io/csv_reader_test.cpp
  io/text_file_writer_test.cpp
  io/sensor_files_test.cpp
  io/yaml_config_test.cpp
  io/run_directory_test.cpp
  io/landmark_files_test.cpp
  io/dataset_import_test.cpp
  io/trajectory_files_test.cpp
  io/fuzz_regression_test.cpp
  experiments/chapter_5_test.cpp
)
# The public data sets beside the repository (../shared/data); the import tests skip without them.
set_source_files_properties(io/dataset_import_test.cpp PROPERTIES COMPILE_DEFINITIONS
  OMNILOC_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
target_include_directories(omniloc_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniloc_tests PRIVATE omniloc_experiments omniloc_warnings GTest::gtest_main)
gtest_discover_tests(omniloc_tests DISCOVERY_TIMEOUT 60)

# Replaces global operator new to count allocations, so it lives in a binary of its own.
add_executable(omniloc_allocation_tests odometry/no_allocation_test.cpp)
target_include_directories(omniloc_allocation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniloc_allocation_tests PRIVATE omniloc_core omniloc_warnings GTest::gtest_main)
gtest_discover_tests(omniloc_allocation_tests)

# estimate's streaming replay: allocations counted (operator new replaced) over runs of two lengths.
add_executable(omniloc_streaming_tests apps/streaming_memory_test.cpp)
target_include_directories(omniloc_streaming_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniloc_streaming_tests PRIVATE omniloc_cli omniloc_warnings GTest::gtest_main)
gtest_discover_tests(omniloc_streaming_tests DISCOVERY_TIMEOUT 60)

# Faults injected into simulated runs: recovery and honesty (docs/reliability.md). One process
# for the suite: its clean runs (a lab survey each, most of the cost) are simulated once for all.
add_executable(omniloc_fault_tests estimator/fault_test.cpp)
target_include_directories(omniloc_fault_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniloc_fault_tests PRIVATE omniloc_experiments omniloc_warnings
                      GTest::gtest_main)
add_test(NAME Faults COMMAND omniloc_fault_tests)
set_tests_properties(Faults PROPERTIES TIMEOUT 120)
add_executable(omniloc_plausibility_tests estimator/plausibility_test.cpp)
target_include_directories(omniloc_plausibility_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniloc_plausibility_tests PRIVATE omniloc_core omniloc_warnings
                      GTest::gtest_main)
gtest_discover_tests(omniloc_plausibility_tests)
# The fault paths without allocation (operator new counted: a binary of its own).
add_executable(omniloc_fault_allocation_tests estimator/fault_no_allocation_test.cpp)
target_include_directories(omniloc_fault_allocation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniloc_fault_allocation_tests PRIVATE omniloc_core omniloc_warnings
                      GTest::gtest_main)
gtest_discover_tests(omniloc_fault_allocation_tests)

# Drives the built CLI as a user would.
add_executable(omniloc_cli_tests apps/cli_test.cpp apps/cli_damaged_input_test.cpp
                                 apps/recorded_data_test.cpp apps/json_output_test.cpp)
# apps/: json_output_test.cpp tests the CLI's JSON helpers (a header) directly.
target_include_directories(omniloc_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                     ${CMAKE_SOURCE_DIR}/apps)
# nlohmann_json: the tests parse the JSON the CLI prints (apps/cli_json.hpp).
target_link_libraries(omniloc_cli_tests PRIVATE omniloc_io omniloc_warnings GTest::gtest_main
                                                nlohmann_json::nlohmann_json)
target_compile_definitions(omniloc_cli_tests PRIVATE OMNILOC_CLI="$<TARGET_FILE:omniloc>"
                           OMNILOC_SHARED_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")
add_dependencies(omniloc_cli_tests omniloc)
gtest_discover_tests(omniloc_cli_tests DISCOVERY_TIMEOUT 60)

# Chapter 5: the camera model and motion solving, image extraction, the augmented filter.
add_subdirectory(camera)
add_subdirectory(vision)
add_subdirectory(augmented)

# Installs into a temporary prefix and builds and runs examples/consumer against it.
add_test(NAME InstallAndConsume
         COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/test_install.sh ${CMAKE_BINARY_DIR})
set_tests_properties(InstallAndConsume PROPERTIES TIMEOUT 300)

# The soak's CI version (scripts/soak.py, docs/reliability.md): ten simulated minutes with every
# sensor, the error bounded and the NEES of each window in its chi-square band.
set(_omniloc_soak_python python3)
if(EXISTS /usr/bin/python3)
  set(_omniloc_soak_python /usr/bin/python3)  # Debian's, with numpy (a pyenv one may lack it)
endif()
execute_process(COMMAND ${_omniloc_soak_python} -c "import numpy" RESULT_VARIABLE _omniloc_no_numpy
                OUTPUT_QUIET ERROR_QUIET)
if(_omniloc_no_numpy)
  message(STATUS "omniloc: Soak10Minutes skipped: numpy not importable by ${_omniloc_soak_python}")
else()
  add_test(NAME Soak10Minutes
           COMMAND ${_omniloc_soak_python} ${CMAKE_SOURCE_DIR}/scripts/soak.py --minutes 10
                   --out ${CMAKE_CURRENT_BINARY_DIR}/soak-10min --cli $<TARGET_FILE:omniloc>)
  set_tests_properties(Soak10Minutes PROPERTIES TIMEOUT 120)
endif()

# The layer rule (docs/architecture.md): lower layers never include higher ones.
add_test(NAME LayerRule COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layers_test.sh
                                ${CMAKE_SOURCE_DIR})

# `omniloc report` (docs/report.md): the Monte Carlo runs give the same results on 1 and 2
# threads; the quick report's page shows results.json's numbers, every caption and image; and
# headless Chromium opens it with no broken image, keeping a screenshot as an artefact
# (artifacts/report.png in the build tree). Skipped where Chromium cannot start.
add_executable(omniloc_report_tests experiments/parallel_test.cpp)
target_include_directories(omniloc_report_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniloc_report_tests PRIVATE omniloc_experiments omniloc_warnings
                      GTest::gtest_main)
gtest_discover_tests(omniloc_report_tests DISCOVERY_TIMEOUT 60)
set(_omniloc_report_expect "")
if(NOT OMNILOC_REPORT_PYTHON STREQUAL "")
  set(_omniloc_report_expect --expect-figures)  # matplotlib is there: every figure must be drawn
endif()
add_test(NAME ReportPageMatchesResults
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/report_test.sh page $<TARGET_FILE:omniloc>
                 ${CMAKE_BINARY_DIR}/artifacts/report-quick ${_omniloc_report_expect})
set_tests_properties(ReportPageMatchesResults PROPERTIES TIMEOUT 120 FIXTURES_SETUP report_quick)
add_test(NAME ReportInBrowser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/report_test.sh browser
                 ${CMAKE_BINARY_DIR}/artifacts/report-quick ${CMAKE_BINARY_DIR}/artifacts/report.png)
set_tests_properties(ReportInBrowser PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED report_quick
                                                SKIP_RETURN_CODE 77)
