# relief_core: the renderer library. Sources are every .cpp under this folder; the folders
# are the architecture (docs/architecture.md), so adding a file needs no edit here.
file(GLOB_RECURSE RELIEF_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(relief_core STATIC ${RELIEF_CORE_SOURCES})
target_include_directories(relief_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(relief_core PUBLIC RELIEF_VERSION="${PROJECT_VERSION}")
# Where "$RELIEF_DATA/" in scene files points when the environment does not say
# (renderer/util/data_path.h): the shared assets' data folder beside the source tree.
set(RELIEF_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Default folder of the shared assets that \$RELIEF_DATA/ names in scene files")
set_property(SOURCE util/data_path.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             RELIEF_DATA_DIR="${RELIEF_DATA_DIR}")
# errno is never read after maths calls; without it sqrt and friends inline to one instruction.
target_compile_options(relief_core PUBLIC -fno-math-errno $<$<BOOL:${RELIEF_NATIVE}>:-march=native>)
# Position independent, for the Python module (python/); without semantic interposition, so that
# calls inside the renderer stay direct and inlinable as in the program.
set_target_properties(relief_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(relief_core PUBLIC -fno-semantic-interposition)
target_link_libraries(relief_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json fmt::fmt TBB::tbb relief_sanitize
  PRIVATE relief_warnings embree OpenImageIO::OpenImageIO OpenEXR::OpenEXR TinyGLTF::TinyGLTF)
target_include_directories(relief_core SYSTEM PRIVATE
  $<TARGET_PROPERTY:tinyobjloader::tinyobjloader,INTERFACE_INCLUDE_DIRECTORIES>)
# relief_plugin_sdk (installed as Relief::plugin_sdk): what a plugin library outside the tree
# compiles with (renderer/shading/plugin_sdk.h). It links against nothing: the program that
# loads the library provides Relief's code. Hidden visibility keeps the library's own symbols
# its own; plugin_sdk.h exports the one entry point.
add_library(relief_plugin_sdk INTERFACE)
target_include_directories(relief_plugin_sdk INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_definitions(relief_plugin_sdk INTERFACE RELIEF_VERSION="${PROJECT_VERSION}")
target_compile_features(relief_plugin_sdk INTERFACE cxx_std_20)
target_compile_options(relief_plugin_sdk INTERFACE -fvisibility=hidden -fvisibility-inlines-hidden)
target_link_libraries(relief_plugin_sdk INTERFACE glm::glm nlohmann_json::nlohmann_json fmt::fmt)
