# A tiny downstream project: proves that an installed gausshand is usable with
# find_package(gausshand CONFIG REQUIRED) and the umbrella target gausshand::gausshand.
cmake_minimum_required(VERSION 3.16)
project(gausshand_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(gausshand CONFIG REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE gausshand::gausshand)
