find_package(benchmark REQUIRED)
add_executable(omniloc_bench odometry_bench.cpp fusion_bench.cpp twist_landmark_bench.cpp
                             augmented_filter_bench.cpp stereo_workload_bench.cpp
                             estimate_cli_bench.cpp)
# omniloc_experiments: the simulator, for the stereo workload's samples (built outside the timing).
# omniloc_cli: estimate_cli_bench times the CLI's own read-estimate-write path.
target_link_libraries(omniloc_bench PRIVATE omniloc_core omniloc_experiments omniloc_cli omniloc_warnings
                                            benchmark::benchmark)

# Chapter 5 images: renderer and landmark extraction (OpenCV), apart from the core's benchmarks.
add_executable(omniloc_vision_bench vision_bench.cpp)
target_link_libraries(omniloc_vision_bench PRIVATE omniloc_vision omniloc_opencv omniloc_warnings
                                                   benchmark::benchmark)
