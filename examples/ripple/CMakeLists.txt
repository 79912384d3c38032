# A detail plugin library outside Relief's tree:
#   cmake -S examples/ripple -B build-ripple -DCMAKE_PREFIX_PATH=<Relief's install prefix>
#   cmake --build build-ripple
#   RELIEF_PLUGIN_PATH=build-ripple relief plugins
cmake_minimum_required(VERSION 3.25)
project(relief_ripple LANGUAGES CXX)
find_package(Relief 0.1 CONFIG REQUIRED)
add_library(ripple MODULE ripple.cpp)
target_link_libraries(ripple PRIVATE Relief::plugin_sdk)
