# Chapter 5 images: the stereo run files, the renderer, landmark extraction and image files.
add_executable(omniloc_vision_tests
  stereo_files_test.cpp
  stereo_renderer_test.cpp
  landmark_extraction_test.cpp
  image_files_test.cpp
  extract_cli_test.cpp
)
target_include_directories(omniloc_vision_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
# The image-file tests write damaged files with OpenCV itself.
target_link_libraries(omniloc_vision_tests PRIVATE omniloc_vision omniloc_io omniloc_opencv PNG::PNG
                                                   omniloc_warnings GTest::gtest_main
                                                   nlohmann_json::nlohmann_json)
# The CLI test drives the built `omniloc simulate`, `extract`, `estimate` and `evaluate`.
target_compile_definitions(omniloc_vision_tests PRIVATE OMNILOC_CLI="$<TARGET_FILE:omniloc>")
add_dependencies(omniloc_vision_tests omniloc)
gtest_discover_tests(omniloc_vision_tests DISCOVERY_TIMEOUT 60)
