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
  # A shared libcubist is found from the installed command wherever the prefix is moved.
  set_target_properties(cubist PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS cubist RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
