cmake_minimum_required(VERSION 3.25)
project(Relief VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

set(RELIEF_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
option(RELIEF_BUILD_TESTS "Build the test suite" ON)
option(RELIEF_BUILD_PYTHON "Build the Python module (python/; needs pybind11-dev, python3-dev)" ON)
# The libFuzzer targets in fuzz/ (clang only): the renderer is then built with the fuzzer's
# coverage instrumentation and, unless RELIEF_SANITIZE says otherwise, address,undefined.
option(RELIEF_FUZZ "Build the libFuzzer targets (fuzz/; needs clang)" OFF)
if(RELIEF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RELIEF_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  if(NOT RELIEF_SANITIZE)
    set(RELIEF_SANITIZE "address,undefined" CACHE STRING "" FORCE)
  endif()
endif()
option(RELIEF_NATIVE "Optimise for the building machine's CPU (-march=native); Relief is built where it runs" ON)
# One floating-point contract for every file: no fused multiply-adds. The compiler would fuse
# different products in different places (in vector and scalar loops, per -march), so a value
# would depend on which loop computed it; MikkTSpace's discrete decisions (a zero uv area, a
# handedness) need products rounded as the reference rounds them.
add_compile_options(-ffp-contract=off)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ReliefWarnings)

find_package(embree 3.13 CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
# Debian's OpenImageIO 2.4 config lists /usr/include/opencv4 as an include path although
# Relief needs no OpenCV headers; drop include paths that do not exist so that configuring
# does not require libopencv-dev.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_existing "")
foreach(_dir IN LISTS _oiio_includes)
  if(EXISTS "${_dir}")
    list(APPEND _oiio_existing "${_dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_existing}")
find_package(OpenEXR CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)

add_subdirectory(renderer)
add_subdirectory(materials)
add_subdirectory(tools)
if(RELIEF_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(ReliefInstall)
if(RELIEF_FUZZ)
  add_subdirectory(fuzz)
endif()
if(RELIEF_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
