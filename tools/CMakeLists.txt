# relief: the command-line program; each subcommand lives in its own cmd_*.cpp.
file(GLOB RELIEF_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(relief ${RELIEF_TOOL_SOURCES})
target_link_libraries(relief PRIVATE relief_core relief_materials relief_warnings CLI11::CLI11
                      OpenImageIO::OpenImageIO embree)
