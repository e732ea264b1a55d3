# `cmake --install`: the library, its public headers, the command, and a CMake package so that
# find_package(cubist CONFIG REQUIRED) gives cubist::cubist.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(CUBIST_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cubist)
install(TARGETS cubist_core EXPORT cubistTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cubistTargets NAMESPACE cubist:: DESTINATION ${CUBIST_CMAKE_DIR})
configure_package_config_file(cmake/cubistConfig.cmake.in ${PROJECT_BINARY_DIR}/cubistConfig.cmake
                              INSTALL_DESTINATION ${CUBIST_CMAKE_DIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cubistConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cubistConfig.cmake ${PROJECT_BINARY_DIR}/cubistConfigVersion.cmake
        DESTINATION ${CUBIST_CMAKE_DIR})
if(TARGET cubist)
  get_target_property(core_type cubist_core TYPE)
  if(core_type STREQUAL "SHARED_LIBRARY")
    # A shared libcubist is found from the engine wherever the prefix is moved, and two folders
    # up in the build tree (libexec/cubist/). One RUNPATH serves both: when the installed one
    # differs, CMake pads the build tree's with ':' for the install to edit in place, and ends it
    # with one, and the loader reads an empty entry as the working directory: run in a
    # downloaded model's folder, the command would load a libpng16.so.16 lying there. (A static
    # libcubist needs none.)
    file(RELATIVE_PATH engine_to_lib ${CMAKE_INSTALL_FULL_LIBEXECDIR}/cubist ${CMAKE_INSTALL_FULL_LIBDIR})
    set_target_properties(cubist_engine PROPERTIES BUILD_WITH_INSTALL_RPATH ON
                          INSTALL_RPATH "$ORIGIN/${engine_to_lib};$ORIGIN/../..")
  endif()
  install(TARGETS cubist RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(TARGETS cubist_engine RUNTIME DESTINATION ${CUBIST_ENGINE_LIBEXEC_DIR})
endif()
