# relief: the command-line program; each subcommand lives in its own cmd_*.cpp.
file(GLOB RELIEF_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(relief ${RELIEF_TOOL_SOURCES})
target_link_libraries(relief PRIVATE relief_core relief_materials relief_warnings CLI11::CLI11
                      OpenImageIO::OpenImageIO embree)
# `relief bench --suite` runs the scenes under scenes/bench and the peer scripts under
# scripts/peers of this source tree.
target_compile_definitions(relief PRIVATE RELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
