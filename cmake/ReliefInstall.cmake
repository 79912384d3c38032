# cmake/ReliefInstall.cmake: `cmake --install build --prefix P` (docs/extending.md).
#   P/bin/relief                      the program
#   P/include/relief/...              every header, as the sources include them ("renderer/...")
#   P/lib/librelief_core.a            the renderer
#   P/lib/librelief_materials.a       the built-in plugins (linked whole: they register themselves)
#   P/lib/cmake/Relief/               find_package(Relief CONFIG): Relief::plugin_sdk, Relief::relief
#   P/lib/pkgconfig/relief.pc         pkg-config: --cflags for a plugin library, --libs for a program
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The built-in plugins as an archive of their objects (relief_materials is an OBJECT library).
add_library(relief_materials_archive STATIC $<TARGET_OBJECTS:relief_materials>)
set_target_properties(relief_materials_archive PROPERTIES OUTPUT_NAME relief_materials)

install(TARGETS relief RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS relief_core relief_materials_archive ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(dir renderer materials)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/relief
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/relief)

set(RELIEF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Relief)
set(RELIEF_INCLUDE_DIR ${CMAKE_INSTALL_INCLUDEDIR}/relief)
set(RELIEF_LIB_DIR ${CMAKE_INSTALL_LIBDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ReliefConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/ReliefConfig.cmake
                              INSTALL_DESTINATION ${RELIEF_CMAKE_DIR}
                              PATH_VARS RELIEF_INCLUDE_DIR RELIEF_LIB_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ReliefConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ReliefConfig.cmake ${CMAKE_BINARY_DIR}/ReliefConfigVersion.cmake
        DESTINATION ${RELIEF_CMAKE_DIR})
# pkg-config wants absolute paths; they are the install prefix's, resolved at install time.
install(CODE "
  set(prefix \"\${CMAKE_INSTALL_PREFIX}\")
  set(RELIEF_PC_INCLUDEDIR \"\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}/relief\")
  set(RELIEF_PC_LIBDIR \"\${prefix}/${CMAKE_INSTALL_LIBDIR}\")
  set(PROJECT_VERSION \"${PROJECT_VERSION}\")
  configure_file(\"${PROJECT_SOURCE_DIR}/cmake/relief.pc.in\"
                 \"\$ENV{DESTDIR}\${prefix}/${CMAKE_INSTALL_LIBDIR}/pkgconfig/relief.pc\" @ONLY)
  message(STATUS \"Installing: \$ENV{DESTDIR}\${prefix}/${CMAKE_INSTALL_LIBDIR}/pkgconfig/relief.pc\")
")
