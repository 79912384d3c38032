# One GoogleTest program per test folder; every test is registered with ctest.
include(GoogleTest)
set(RELIEF_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Shared assets (Khronos models, textures)")

function(relief_add_test_folder folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(relief_${folder}_tests ${sources})
  target_link_libraries(relief_${folder}_tests PRIVATE relief_core relief_materials
                        relief_warnings GTest::gtest_main OpenImageIO::OpenImageIO embree)
  target_compile_definitions(relief_${folder}_tests PRIVATE
    RELIEF_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
    RELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RELIEF_SHARED_DIR="${RELIEF_SHARED_DIR}"
    RELIEF_BINARY="$<TARGET_FILE:relief>")
  add_dependencies(relief_${folder}_tests relief)
  gtest_discover_tests(relief_${folder}_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${folder})
endfunction()

relief_add_test_folder(unit)
relief_add_test_folder(stat)
relief_add_test_folder(render)

# Formatting is part of the suite (STYLE.md: clang-format checked in CI).
add_test(NAME clang_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
set_tests_properties(clang_format PROPERTIES LABELS style)

# Micro-benchmarks of the per-vertex pieces (Google Benchmark); built, not run by ctest.
find_package(benchmark CONFIG REQUIRED)
add_executable(relief_micro_bench bench/micro_bench.cpp)
target_link_libraries(relief_micro_bench PRIVATE relief_core relief_materials relief_warnings
                      benchmark::benchmark embree)
