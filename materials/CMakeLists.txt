# relief_materials: one plugin per file. An OBJECT library, so that every plugin's static
# registrar is linked into each program (a static archive would let the linker drop them).
file(GLOB_RECURSE RELIEF_PLUGIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(relief_materials OBJECT ${RELIEF_PLUGIN_SOURCES})
set_target_properties(relief_materials PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(relief_materials PUBLIC relief_core PRIVATE relief_warnings)
