# The libFuzzer targets (RELIEF_FUZZ=ON, with clang; `make fuzz`, scripts/fuzz.sh). Each links
# the renderer built with -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists).
set(RELIEF_FUZZ_TARGETS fuzz_scene_file fuzz_gltf fuzz_mesh_file fuzz_texture fuzz_compare_unit)
foreach(target IN LISTS RELIEF_FUZZ_TARGETS)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE relief_core relief_materials relief_warnings)
  target_compile_definitions(${target} PRIVATE
    RELIEF_FUZZ_FIXTURES="${PROJECT_SOURCE_DIR}/tests/fixtures")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(relief_fuzzers DEPENDS ${RELIEF_FUZZ_TARGETS})
