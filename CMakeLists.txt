cmake_minimum_required(VERSION 3.25)
project(omniloc VERSION 0.1.0 LANGUAGES CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OMNILOC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OMNILOC_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(OMNILOC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OMNILOC_BUILD_PYTHON "Build the Python bindings (python/; skipped when pybind11 or Python is missing)" ON)
option(OMNILOC_BUILD_FUZZERS "Build the readers' libFuzzer targets (fuzz/; clang: the fuzz preset)" OFF)
# From scratch (CI, scripts/test.sh, scripts/demo.sh, the fuzz preset) most of a file's compile
# time is parsing Eigen, gtest and the standard library: compiling a target's sources in
# batches of 16 parses them once per batch, 1.6x faster (docs/performance.md, "Build time").
# Off by default: an edit then recompiles its whole batch.
option(OMNILOC_UNITY_BUILD "Compile each target's sources in batches (faster from scratch)" OFF)
if(OMNILOC_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 16)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG QUIET)
# The CLI's JSON output (apps/omniloc/json_output.hpp); the apps only, never the libraries.
find_package(nlohmann_json 3 REQUIRED)

add_library(omniloc_warnings INTERFACE)
target_compile_options(omniloc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                  -Wno-sign-conversion)
if(OMNILOC_SANITIZE)
  target_compile_options(omniloc_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(omniloc_warnings INTERFACE -fsanitize=address,undefined)
endif()

# Core: pure functions and value types (geometry, platform, kinematics, odometry, sensors,
# camera, filters, estimator). Depends on Eigen only; no file or console I/O. The layers beside
# it (sim, eval, calibration) link it; docs/architecture.md has the rules, and the build checks
# them (scripts/check_layers.sh).
add_library(omniloc_core
  src/geometry/increment2.cpp
  src/geometry/timed_pose.cpp
  src/platform/platform.cpp
  src/kinematics/wheel_displacement.cpp
  src/kinematics/steering_direction_cache.cpp
  src/kinematics/wheel_admissibility.cpp
  src/filters/chi_square.cpp
  src/filters/dead_reckoning_filter.cpp
  src/filters/absolute_filter.cpp
  src/filters/augmented_filter.cpp
  src/sensors/gyro_integrator.cpp
  src/sensors/tracker_calibration.cpp
  src/sensors/landmark_map.cpp
  src/sensors/range_bearing_model.cpp
  src/camera/stereo_camera.cpp
  src/camera/stereo_pose.cpp
  src/geometry/point_registration.cpp
  src/odometry/twist_odometry_model.cpp
  src/filters/measurement_model.cpp
  src/estimator/landmark_initialisation.cpp
  src/estimator/stereo_settings.cpp
  src/estimator/estimator.cpp
  src/kinematics/kinematic_solver.cpp
  src/kinematics/inverse_kinematics.cpp
  src/odometry/pose_propagation.cpp
  src/odometry/odometry_model.cpp
  src/odometry/dead_reckoning.cpp
)
add_library(omniloc::core ALIAS omniloc_core)
target_include_directories(omniloc_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(omniloc_core PUBLIC Eigen3::Eigen
                                   PRIVATE $<BUILD_INTERFACE:omniloc_warnings>)

# The simulator of the platform and its sensors (ground truth, readings, images).
add_library(omniloc_sim
  src/sim/camera_pattern.cpp
  src/sim/motion_plan.cpp
  src/sim/random_streams.cpp
  src/sim/simulator_config.cpp
  src/sim/simulator.cpp
  src/sim/sensor_simulation.cpp
  src/sim/stereo_renderer.cpp
  src/sim/stereo_scene.cpp
  src/sim/stereo_simulation.cpp
)
add_library(omniloc::sim ALIAS omniloc_sim)
target_link_libraries(omniloc_sim PUBLIC omniloc_core PRIVATE $<BUILD_INTERFACE:omniloc_warnings>)

# Evaluation: end-pose error, RMSE, NEES against a ground truth.
add_library(omniloc_eval
  src/eval/trajectory_metrics.cpp
)
add_library(omniloc::eval ALIAS omniloc_eval)
target_link_libraries(omniloc_eval PUBLIC omniloc_core PRIVATE $<BUILD_INTERFACE:omniloc_warnings>)

# Calibration tools for every sensor model.
add_library(omniloc_calibration
  src/calibration/camera_calibration.cpp
  src/calibration/tracker_survey_calibration.cpp
  src/calibration/error_moments.cpp
  src/calibration/gyro_calibration.cpp
  src/calibration/odometry_calibration.cpp
  src/calibration/tracker_delay.cpp
  src/calibration/twist_calibration.cpp
  src/calibration/landmark_sensor_calibration.cpp
)
add_library(omniloc::calibration ALIAS omniloc_calibration)
target_link_libraries(omniloc_calibration PUBLIC omniloc_core omniloc_eval
                                          PRIVATE $<BUILD_INTERFACE:omniloc_warnings>)

# I/O: YAML configuration, CSV run logs and estimate files.
add_library(omniloc_io
  src/io/input_error.cpp
  src/io/printable_text.cpp
  src/io/csv.cpp
  src/io/csv_reader.cpp
  src/io/sample_reader.cpp
  src/io/text_file_writer.cpp
  src/io/estimate_writer.cpp
  src/io/yaml_file.cpp
  src/io/yaml_config.cpp
  src/io/run_directory.cpp
  src/io/sensor_files.cpp
  src/io/tracker_calibration_file.cpp
  src/io/landmark_files.cpp
  src/io/camera_pattern_file.cpp
  src/io/dataset_import.cpp
  src/io/stereo_files.cpp
  src/io/trajectory_files.cpp
)
add_library(omniloc::io ALIAS omniloc_io)
target_link_libraries(omniloc_io PUBLIC omniloc_core omniloc_sim omniloc_eval omniloc_calibration
                                        yaml-cpp PRIVATE $<BUILD_INTERFACE:omniloc_warnings>)

# Vision: landmark extraction from grey images (OpenCV) and image files. See src/vision.
add_subdirectory(src/vision)

# Experiments: the thesis's experiments reproduced on the simulator (used by the report).
add_library(omniloc_experiments
  src/experiments/scenario.cpp
  src/experiments/run_pipeline.cpp
  src/experiments/run_options.cpp
  src/experiments/table_2_1.cpp
  src/experiments/chapter_6.cpp
  src/experiments/chapter_5.cpp
  src/experiments/calibration_runs.cpp
  src/experiments/chapter_3.cpp
)
add_library(omniloc::experiments ALIAS omniloc_experiments)
target_link_libraries(omniloc_experiments PUBLIC omniloc_io omniloc_vision PRIVATE omniloc_warnings)

add_library(omniloc_all INTERFACE)
add_library(omniloc::omniloc ALIAS omniloc_all)
target_link_libraries(omniloc_all INTERFACE omniloc_core omniloc_io)

# The CLI is thin: argument parsing and calls into the libraries.
# The commands are a library of their own so that bench/ can time the real read-estimate-write
# path in process (not installed).
add_library(omniloc_cli STATIC
  apps/omniloc/commands.cpp
  apps/omniloc/report.cpp
  apps/omniloc/report_data.cpp
  apps/omniloc/report_json.cpp
  apps/omniloc/report_figures.cpp
  apps/omniloc/report_page.cpp
  apps/omniloc/report_recorded.cpp
  apps/omniloc/calibrate.cpp
  apps/omniloc/import.cpp
  apps/omniloc/extract.cpp
)
target_include_directories(omniloc_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(omniloc_cli PUBLIC omniloc_experiments omniloc_vision
                                  PRIVATE omniloc_warnings nlohmann_json::nlohmann_json)
# The report's figures (scripts/report_figures.py): a python3 that imports matplotlib and numpy
# (Debian's /usr/bin/python3 first: a pyenv python3 on PATH may lack them), tried again at run
# time with python3 and /usr/bin/python3 (apps/omniloc/report_figures.cpp); the source tree for
# the script and for the page's links to docs/.
set(OMNILOC_REPORT_PYTHON "")
foreach(_omniloc_python /usr/bin/python3 python3)
  execute_process(COMMAND ${_omniloc_python} -c "import matplotlib, numpy"
                  RESULT_VARIABLE _omniloc_no_matplotlib OUTPUT_QUIET ERROR_QUIET)
  if(_omniloc_no_matplotlib EQUAL 0)
    set(OMNILOC_REPORT_PYTHON ${_omniloc_python})
    break()
  endif()
endforeach()
if(OMNILOC_REPORT_PYTHON STREQUAL "")
  message(STATUS "omniloc: no python3 with matplotlib: `omniloc report` writes tables only")
endif()
set_source_files_properties(apps/omniloc/report_figures.cpp PROPERTIES COMPILE_DEFINITIONS
  "OMNILOC_SOURCE_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\";OMNILOC_REPORT_PYTHON=\"${OMNILOC_REPORT_PYTHON}\"")
# The real-data accuracy's data sets: $OMNILOC_DATA_DIR, else the source tree's ../shared/data.
set_source_files_properties(apps/omniloc/report_recorded.cpp PROPERTIES COMPILE_DEFINITIONS
  "OMNILOC_SOURCE_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\"")
add_executable(omniloc apps/omniloc/main.cpp)
target_link_libraries(omniloc PRIVATE omniloc_cli omniloc_warnings)
# `omniloc --version`: the project's version and the commit the build was configured from
# ("unknown" outside a git checkout; configure again to update it).
set(OMNILOC_GIT_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD
                  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                  RESULT_VARIABLE omniloc_git_result OUTPUT_VARIABLE omniloc_git_commit
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(omniloc_git_result EQUAL 0 AND NOT omniloc_git_commit STREQUAL "")
    set(OMNILOC_GIT_COMMIT "${omniloc_git_commit}")
  endif()
endif()
target_compile_definitions(omniloc PRIVATE OMNILOC_VERSION="${omniloc_VERSION}"
                                           OMNILOC_GIT_COMMIT="${OMNILOC_GIT_COMMIT}")
if(TARGET CLI11::CLI11)
  target_link_libraries(omniloc_cli PUBLIC CLI11::CLI11)
endif()

include(cmake/install.cmake)

# A layer that includes a higher one fails the build (docs/architecture.md).
add_custom_target(check_layers ALL COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_layers.sh
                  COMMENT "Checking the layer rule" VERBATIM)
add_dependencies(omniloc_core check_layers)

if(OMNILOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OMNILOC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(OMNILOC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(OMNILOC_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
