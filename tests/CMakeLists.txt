# One GoogleTest program per test folder; every test is registered with ctest.
include(GoogleTest)
set(RELIEF_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Shared assets (Khronos models, textures)")

# The reference implementations some tests compare with (npm packages, tests/oracle): CMake
# copies their manifest and scripts to RELIEF_ORACLE_DIR, and the fixture test
# npm_oracles_install runs `npm ci` there; the tests that need them require the fixture.
set(RELIEF_ORACLE_DIR "${CMAKE_BINARY_DIR}/oracle")
find_program(RELIEF_NODE node)
find_program(RELIEF_NPM npm)
foreach(file package.json package-lock.json mikktspace_oracle.mjs gltf_validator.mjs)
  configure_file(oracle/${file} ${RELIEF_ORACLE_DIR}/${file} COPYONLY)
endforeach()
add_test(NAME npm_oracles_install
         COMMAND ${CMAKE_COMMAND} -DORACLE_DIR=${RELIEF_ORACLE_DIR} -DNPM=${RELIEF_NPM}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/oracle/install_oracles.cmake)
set_tests_properties(npm_oracles_install PROPERTIES FIXTURES_SETUP npm_oracles LABELS oracle
                     TIMEOUT 300)

# Helpers shared by several test folders (tests/common).
file(GLOB RELIEF_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(relief_test_support STATIC ${RELIEF_TEST_SUPPORT_SOURCES})
target_link_libraries(relief_test_support PUBLIC relief_core PRIVATE relief_warnings
                      TinyGLTF::TinyGLTF)

# relief_add_test_folder(folder [PROPERTIES <ctest properties>...]): the properties are set on
# every test discovered in the folder, after LABELS <folder>.
function(relief_add_test_folder folder)
  cmake_parse_arguments(arg "" "" "PROPERTIES" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(relief_${folder}_tests ${sources})
  target_link_libraries(relief_${folder}_tests PRIVATE relief_core relief_materials
                        relief_test_support relief_warnings GTest::gtest_main
                        OpenImageIO::OpenImageIO embree)
  target_compile_definitions(relief_${folder}_tests PRIVATE
    RELIEF_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
    RELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RELIEF_SHARED_DIR="${RELIEF_SHARED_DIR}"
    RELIEF_BINARY="$<TARGET_FILE:relief>"
    RELIEF_ORACLE_DIR="${RELIEF_ORACLE_DIR}"
    RELIEF_NODE="$<IF:$<BOOL:${RELIEF_NODE}>,${RELIEF_NODE},node>")
  add_dependencies(relief_${folder}_tests relief)
  gtest_discover_tests(relief_${folder}_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${folder} ${arg_PROPERTIES})
endfunction()

relief_add_test_folder(unit)
# Plugin libraries for tests/unit/plugin_library_test.cpp (tests/plugin_libraries): a good one
# and one of each fault, each alone in its folder (`--plugins DIR` loads every *.so of a folder).
set(RELIEF_TEST_PLUGIN_DIR "${CMAKE_CURRENT_BINARY_DIR}/plugin_libraries")
foreach(name test_matte broken clash wrong_version wrong_layout not_a_plugin missing_symbol)
  add_library(relief_test_plugin_${name} MODULE plugin_libraries/${name}.cpp)
  target_link_libraries(relief_test_plugin_${name} PRIVATE relief_plugin_sdk)
  set_target_properties(relief_test_plugin_${name} PROPERTIES OUTPUT_NAME ${name}
                        LIBRARY_OUTPUT_DIRECTORY "${RELIEF_TEST_PLUGIN_DIR}/${name}")
  add_dependencies(relief_unit_tests relief_test_plugin_${name})
endforeach()
target_compile_definitions(relief_unit_tests PRIVATE
                           RELIEF_TEST_PLUGIN_DIR="${RELIEF_TEST_PLUGIN_DIR}")
relief_add_test_folder(stat)
relief_add_test_folder(render)
relief_add_test_folder(oracle PROPERTIES FIXTURES_REQUIRED npm_oracles)

# Relief installed into a temporary prefix, the examples built against it (CMake and
# pkg-config), loaded and rendered with, and a program linking the library (docs/extending.md).
add_test(NAME install_and_examples
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(install_and_examples PROPERTIES LABELS install TIMEOUT 600)

# A scene built in Blender 3.4, rendered by Cycles, exported to glTF (KHR_texture_transform and
# KHR_lights_punctual required, COLOR_0) and rendered by Relief (scripts/peers/compare_roundtrip.sh):
# fails when a channel's mean (over the image or one of the floor's four corners) is off by more
# than 10 % or the 8x8 blocks' p90 difference exceeds 15 % (measured at 64 spp: 0.91-0.98, p90
# 0.080; the materials differ: Principled against glTF's BRDF). Skipped (77) without Blender.
add_test(NAME peers_blender_roundtrip
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/peers/compare_roundtrip.sh 64 2
                 ${CMAKE_CURRENT_BINARY_DIR}/blender-roundtrip)
set_tests_properties(peers_blender_roundtrip PROPERTIES LABELS peers SKIP_RETURN_CODE 77
                     TIMEOUT 600 ENVIRONMENT "RELIEF=$<TARGET_FILE:relief>;PYTHON=${RELIEF_PYTHON_EXECUTABLE}")

# `import relief` against the program (python/tests, pytest): arrays equal to relief render's EXR,
# dicts as scenes, errors as ValueError, plugins and plugin libraries, compare's metrics.
if(RELIEF_BUILD_PYTHON)
  add_test(NAME python_module
           COMMAND ${RELIEF_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_module PROPERTIES LABELS python TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RELIEF_BINARY=$<TARGET_FILE:relief>;RELIEF_SOURCE_DIR=${PROJECT_SOURCE_DIR};RELIEF_TEST_PLUGIN_DIR=${RELIEF_TEST_PLUGIN_DIR}")
endif()

# `relief schema` against the scene loader (tests/schema/validate_scenes.py, python3-jsonschema):
# every shipped scene validates; what the loader refuses, the schema refuses.
if(NOT RELIEF_PYTHON_EXECUTABLE)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  set(RELIEF_PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
endif()
add_test(NAME scene_schema
         COMMAND ${RELIEF_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/schema/validate_scenes.py
                 $<TARGET_FILE:relief> ${PROJECT_SOURCE_DIR})
set_tests_properties(scene_schema PROPERTIES LABELS unit TIMEOUT 300)

# Formatting is part of the suite (clang-format is checked in CI).
add_test(NAME clang_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
set_tests_properties(clang_format PROPERTIES LABELS style)

# Micro-benchmarks of the per-vertex pieces (Google Benchmark); built, not run by ctest.
find_package(benchmark CONFIG REQUIRED)
add_executable(relief_micro_bench bench/micro_bench.cpp)
target_link_libraries(relief_micro_bench PRIVATE relief_core relief_materials relief_test_support
                      relief_warnings benchmark::benchmark embree)

# `relief bench --suite` with Blender Cycles and Embree's tutorial beside it
# (bench/suite_peers_test.sh): every row with a Cycles peer gets Cycles' time, POM keeps "-",
# flat and dense get the tutorial's when it is installed. About 30 s. Skipped (77) without
# Blender or the shared textures.
add_test(NAME peers_bench_suite
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench/suite_peers_test.sh $<TARGET_FILE:relief>)
set_tests_properties(peers_bench_suite PROPERTIES LABELS peers SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT "RELIEF_DATA=${RELIEF_SHARED_DIR}/data")

# A comparison as a Slurm job array on a throw-away cluster (scripts/slurm), against the same
# comparison in one process. Skipped (exit 77) only where Slurm is not installed.
add_test(NAME slurm_compare
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_compare_test.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:relief>)
set_tests_properties(slurm_compare PROPERTIES LABELS cluster SKIP_RETURN_CODE 77 TIMEOUT 300
                     RUN_SERIAL TRUE)

# The path tracer against Blender Cycles on scenes/bench/flat.json (docs/testing.md, "Against
# Blender Cycles"): fails when their 8x8-block relMSE exceeds 1.5 times what the noise of both
# gives (measured 0.94 and 1.12; with one scattering event more in Relief, 2.59 and 2.75).
# 128 spp, about 45 s.
# Skipped (exit 77) only where Blender is not installed.
add_test(NAME peers_cycles_image
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/peers/compare_image.sh 128 2
                 ${CMAKE_CURRENT_BINARY_DIR}/cycles-image)
set_tests_properties(peers_cycles_image PROPERTIES LABELS peers SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT RELIEF=$<TARGET_FILE:relief>)
# The map-based detail techniques against Cycles on the ambientCG brick plane
# (scripts/peers/compare_detail.sh): none, normal (Normal Map node), bump (Bump node) and
# displacement at 60, 30 and 10 degrees, Relief with Cycles' fixes (bend, terminator chiang, bump
# step cycles, point lookups). Fails when a gap is above its bound (relMSE 0.002 for normal,
# 0.005 for bump, 3x the noise floor for displacement; measured at 64 spp: 2e-5-1.6e-4 and
# 3e-5-7e-5, 1.2-1.5x noise). 32 spp, about 2 minutes. Skipped (77) without Blender or the
# shared textures.
add_test(NAME peers_cycles_detail
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/peers/compare_detail.sh 32 2
                 ${CMAKE_CURRENT_BINARY_DIR}/cycles-detail)
set_tests_properties(peers_cycles_detail PROPERTIES LABELS peers SKIP_RETURN_CODE 77 TIMEOUT 900
                     ENVIRONMENT "RELIEF=$<TARGET_FILE:relief>;RELIEF_SHARED_DIR=${RELIEF_SHARED_DIR}")
# The bump terminator against Cycles on the Khronos NormalTangentTest (Lambert 0.8 with its
# normal map, a sun from normalize(-1, 1, 1)): scripts/peers/compare_normal_tangent.sh fails when
# Relief with `terminator: chiang` is more than 1 % brighter or darker than Cycles on the
# normal-mapped slopes (measured at 64 spp: -0.25 %; without the term +3.5 %). 32 spp, under a
# minute. Skipped (77) without Blender or the shared model.
add_test(NAME peers_cycles_normal_tangent
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/peers/compare_normal_tangent.sh 32 2
                 ${CMAKE_CURRENT_BINARY_DIR}/cycles-normal-tangent)
set_tests_properties(peers_cycles_normal_tangent PROPERTIES LABELS peers SKIP_RETURN_CODE 77
                     TIMEOUT 600
                     ENVIRONMENT "RELIEF=$<TARGET_FILE:relief>;RELIEF_SHARED_DIR=${RELIEF_SHARED_DIR}")
# relief bake against Cycles' "Selected to Active" tangent-space bake on a bumpy sphere and a
# riveted panel built with relief export (scripts/peers/compare_bake.sh): fails when the maps
# differ by a median of 0.5 degrees or a p99 of 3 over fully covered texels away from island
# borders (measured at 512^2: median 0.108 / 0.030, p99 2.25 / 0.57), or when LOW rendered with
# Relief's bake is further from HIGH than with Blender's (interior relMSE 0.00886 against 0.00887,
# 0.00868 against 0.00869). 512^2, about 25 s (at 256^2 the sphere's p99 is 3.6: Cycles filters
# each texel's 16 samples with its 1.5-px Blackman-Harris, Relief boxes them in the texel).
# Skipped (77) without Blender.
add_test(NAME peers_cycles_bake
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/peers/compare_bake.sh 512 2
                 ${CMAKE_CURRENT_BINARY_DIR}/cycles-bake)
set_tests_properties(peers_cycles_bake PROPERTIES LABELS peers SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT RELIEF=$<TARGET_FILE:relief>)
# The same check with a point light, a tilted rect light and a dim sky (scenes/peers/lamps.json):
# Cycles' light units (relief_blender.py), the rect light's sampling and MIS, and that a ray
# passes through a rect light as shadow rays do (until the seventh session the path ended at
# one, which hid the sky behind it from BSDF-sampled rays: verdict 1.60 and 1.65).
add_test(NAME peers_cycles_lamps
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/peers/compare_image.sh 128 2
                 ${CMAKE_CURRENT_BINARY_DIR}/cycles-lamps ${PROJECT_SOURCE_DIR}/scenes/peers/lamps.json)
set_tests_properties(peers_cycles_lamps PROPERTIES LABELS peers SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT RELIEF=$<TARGET_FILE:relief>)
