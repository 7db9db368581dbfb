find_package(benchmark REQUIRED)
add_executable(omniloc_bench odometry_bench.cpp fusion_bench.cpp)
target_link_libraries(omniloc_bench PRIVATE omniloc_core omniloc_warnings benchmark::benchmark)
