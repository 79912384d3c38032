# relief: the command-line program; each subcommand lives in its own cmd_*.cpp.
file(GLOB RELIEF_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(relief ${RELIEF_TOOL_SOURCES})
# Plugin libraries (renderer/shading/plugin_sdk.h) link against nothing and resolve their
# references to Relief against this program: it exports its symbols, and takes the whole of
# relief_core, so that every SDK function is there whether or not the program calls it.
set_target_properties(relief PROPERTIES ENABLE_EXPORTS ON)
target_link_options(relief PRIVATE "LINKER:--whole-archive" "$<TARGET_FILE:relief_core>"
                    "LINKER:--no-whole-archive")
target_link_libraries(relief PRIVATE relief_core relief_materials
                      relief_warnings CLI11::CLI11 OpenImageIO::OpenImageIO embree ${CMAKE_DL_LIBS})
# `relief bench --suite` runs the scenes under scenes/bench and the peer scripts under
# scripts/peers of this source tree.
target_compile_definitions(relief PRIVATE RELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
