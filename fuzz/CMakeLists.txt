# libFuzzer targets of the readers (docs/reliability.md, "Fuzzing"): one per reader, each
# NAME_fuzz.cpp built into NAME_fuzz. Configured by the fuzz preset (clang, ASan, UBSan; the
# libraries built with -fsanitize=fuzzer-no-link) and run by scripts/fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OMNILOC_BUILD_FUZZERS needs clang's libFuzzer: cmake --preset fuzz")
endif()

set(OMNILOC_FUZZ_TARGETS
  odometry_csv gyro_csv tracker_csv twist_csv groundtruth_csv estimate_csv stereo_csv
  stereo_frames_csv landmark_obs_csv landmark_map_csv survey_csv camera_pattern_csv
  estimator_config run_yaml tracker_calibration trajectory mrclam_import litw_import)

add_library(omniloc_fuzz_support STATIC fuzz_support.cpp import_checks.cpp)
target_include_directories(omniloc_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniloc_fuzz_support PUBLIC omniloc_io PRIVATE omniloc_warnings)

# `cmake --build build/fuzz --target omniloc_fuzzers` builds these and only what they link.
add_custom_target(omniloc_fuzzers)
foreach(name IN LISTS OMNILOC_FUZZ_TARGETS)
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE omniloc_fuzz_support omniloc_warnings)
  # libFuzzer's main; the sanitizers come with the preset's flags.
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  add_dependencies(omniloc_fuzzers ${name}_fuzz)
endforeach()
