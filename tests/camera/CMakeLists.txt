# The stereo camera (thesis Chapter 5): camera model, motion solving, camera calibration.
add_executable(omniloc_camera_tests
  stereo_camera_test.cpp
  point_registration_test.cpp
  stereo_pose_test.cpp
  camera_calibration_test.cpp
  camera_calibration_cli_test.cpp
  camera_calibration_images_test.cpp
)
target_include_directories(omniloc_camera_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
# vision: the pattern's extraction from its rendered images.
target_link_libraries(omniloc_camera_tests PRIVATE omniloc_vision omniloc_io omniloc_warnings
                                                   GTest::gtest_main nlohmann_json::nlohmann_json)
# The CLI tests drive the built `omniloc calibrate camera` as a user would.
target_compile_definitions(omniloc_camera_tests PRIVATE OMNILOC_CLI="$<TARGET_FILE:omniloc>")
add_dependencies(omniloc_camera_tests omniloc)
gtest_discover_tests(omniloc_camera_tests DISCOVERY_TIMEOUT 60)
