cmake_minimum_required(VERSION 3.25)
project(omniloc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OMNILOC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OMNILOC_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(OMNILOC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG QUIET)

add_library(omniloc_warnings INTERFACE)
target_compile_options(omniloc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                  -Wno-sign-conversion)
if(OMNILOC_SANITIZE)
  target_compile_options(omniloc_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(omniloc_warnings INTERFACE -fsanitize=address,undefined)
endif()

# Core: pure functions and value types. Depends on Eigen only; no file or console I/O.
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
  src/calibration/camera_calibration.cpp
  src/sim/camera_pattern.cpp
  src/odometry/twist_odometry_model.cpp
  src/filters/measurement_model.cpp
  src/estimator/landmark_initialisation.cpp
  src/estimator/stereo_settings.cpp
  src/estimator/estimator.cpp
  src/calibration/tracker_survey_calibration.cpp
  src/calibration/error_moments.cpp
  src/calibration/gyro_calibration.cpp
  src/calibration/odometry_calibration.cpp
  src/calibration/tracker_delay.cpp
  src/calibration/twist_calibration.cpp
  src/calibration/landmark_sensor_calibration.cpp
  src/kinematics/kinematic_solver.cpp
  src/kinematics/inverse_kinematics.cpp
  src/odometry/pose_propagation.cpp
  src/odometry/odometry_model.cpp
  src/odometry/dead_reckoning.cpp
  src/sim/motion_plan.cpp
  src/sim/random_streams.cpp
  src/sim/simulator_config.cpp
  src/sim/simulator.cpp
  src/sim/sensor_simulation.cpp
  src/sim/stereo_renderer.cpp
  src/sim/stereo_scene.cpp
  src/sim/stereo_simulation.cpp
  src/eval/trajectory_metrics.cpp
)
add_library(omniloc::core ALIAS omniloc_core)
target_include_directories(omniloc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(omniloc_core PUBLIC Eigen3::Eigen PRIVATE omniloc_warnings)

# I/O: YAML configuration, CSV run logs and estimate files.
add_library(omniloc_io
  src/io/input_error.cpp
  src/io/csv.cpp
  src/io/yaml_config.cpp
  src/io/run_directory.cpp
  src/io/sensor_files.cpp
  src/io/tracker_calibration_file.cpp
  src/io/landmark_files.cpp
  src/io/camera_pattern_file.cpp
  src/io/dataset_import.cpp
  src/io/stereo_files.cpp
)
add_library(omniloc::io ALIAS omniloc_io)
target_link_libraries(omniloc_io PUBLIC omniloc_core yaml-cpp PRIVATE omniloc_warnings)

# Vision: landmark extraction from grey images (OpenCV) and image files. See src/vision.
add_subdirectory(src/vision)

# Experiments: the thesis's experiments reproduced on the simulator (used by the report).
add_library(omniloc_experiments
  src/experiments/scenario.cpp
  src/experiments/run_pipeline.cpp
  src/experiments/table_2_1.cpp
  src/experiments/chapter_6.cpp
  src/experiments/calibration_runs.cpp
  src/experiments/chapter_3.cpp
)
add_library(omniloc::experiments ALIAS omniloc_experiments)
target_link_libraries(omniloc_experiments PUBLIC omniloc_io omniloc_vision PRIVATE omniloc_warnings)

add_library(omniloc_all INTERFACE)
add_library(omniloc::omniloc ALIAS omniloc_all)
target_link_libraries(omniloc_all INTERFACE omniloc_core omniloc_io)

# The CLI is thin: argument parsing and calls into the libraries.
add_executable(omniloc
  apps/omniloc/main.cpp
  apps/omniloc/commands.cpp
  apps/omniloc/report.cpp
  apps/omniloc/calibrate.cpp
  apps/omniloc/import.cpp
  apps/omniloc/extract.cpp
)
target_include_directories(omniloc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(omniloc PRIVATE omniloc_experiments omniloc_vision omniloc_warnings)
if(TARGET CLI11::CLI11)
  target_link_libraries(omniloc PRIVATE CLI11::CLI11)
endif()

if(OMNILOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OMNILOC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
