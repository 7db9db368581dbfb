# A program that uses an installed omniloc: cmake -S examples/consumer -B build-consumer
#   -DCMAKE_PREFIX_PATH=/where/omniloc/is/installed
cmake_minimum_required(VERSION 3.25)
project(omniloc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(omniloc 0.1 CONFIG REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE omniloc::core)
