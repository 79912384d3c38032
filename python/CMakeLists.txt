# python/: `import relief` (pybind11; Debian's pybind11-dev and python3-dev). Built for Debian's
# /usr/bin/python3 when there is one (its NumPy is python3-numpy), importable from the build tree
# (PYTHONPATH=build/python) and installed by `cmake --install` into the prefix's site-packages
# (docs/python.md).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)
# The module holds the renderer as the program does: all of relief_core, every built-in plugin,
# and the tools' render options (one pipeline with `relief render`).
pybind11_add_module(relief_python NO_EXTRAS relief_module.cpp ${PROJECT_SOURCE_DIR}/tools/render_options.cpp)
set_target_properties(relief_python PROPERTIES OUTPUT_NAME relief
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_options(relief_python PRIVATE "LINKER:--whole-archive" "$<TARGET_FILE:relief_core>"
                    "LINKER:--no-whole-archive")
target_link_libraries(relief_python PRIVATE relief_core relief_materials relief_warnings
                      CLI11::CLI11 OpenImageIO::OpenImageIO embree ${CMAKE_DL_LIBS})
# Plugin libraries find Relief's functions in the module: its symbols are exported (pybind11
# hides them by default).
set_target_properties(relief_python PROPERTIES CXX_VISIBILITY_PRESET default
                      VISIBILITY_INLINES_HIDDEN OFF)
# Debian's layout for modules of every Python 3 (PYTHONPATH=P/lib/python3/dist-packages).
set(RELIEF_PYTHON_SITE "lib/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the Python module, under the prefix")
install(TARGETS relief_python LIBRARY DESTINATION ${RELIEF_PYTHON_SITE})
set(RELIEF_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
