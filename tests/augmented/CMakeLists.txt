# The augmented EKF (thesis 5.9, 5.8.1-5.8.3): filters/augmented_filter.hpp.
add_executable(omniloc_augmented_tests augmented_filter_test.cpp augmented_consistency_test.cpp)
target_include_directories(omniloc_augmented_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(omniloc_augmented_tests PRIVATE omniloc_core omniloc_warnings
                      GTest::gtest_main)
gtest_discover_tests(omniloc_augmented_tests DISCOVERY_TIMEOUT 60)

# Replaces global operator new to count allocations, so it lives in a binary of its own.
add_executable(omniloc_augmented_allocation_tests augmented_no_allocation_test.cpp)
target_include_directories(omniloc_augmented_allocation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(omniloc_augmented_allocation_tests PRIVATE omniloc_core omniloc_warnings
                      GTest::gtest_main)
gtest_discover_tests(omniloc_augmented_allocation_tests)
