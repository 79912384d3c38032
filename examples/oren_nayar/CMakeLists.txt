# A BSDF plugin library outside Relief's tree:
#   cmake -S examples/oren_nayar -B build-oren-nayar -DCMAKE_PREFIX_PATH=<Relief's install prefix>
#   cmake --build build-oren-nayar
#   RELIEF_PLUGIN_PATH=build-oren-nayar relief plugins
cmake_minimum_required(VERSION 3.25)
project(relief_oren_nayar LANGUAGES CXX)
find_package(Relief 0.1 CONFIG REQUIRED)
add_library(oren_nayar MODULE oren_nayar.cpp)
target_link_libraries(oren_nayar PRIVATE Relief::plugin_sdk)
