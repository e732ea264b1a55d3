cmake_minimum_required(VERSION 3.25)
project(cubist VERSION 0.1.0 LANGUAGES C CXX)

# Built on its own, cubist builds everything; added to another project (add_subdirectory,
# FetchContent) only the library, without forcing a build type, flags or dependencies on it.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)

option(CUBIST_CLI "Build the cubist command (needs CLI11, nlohmann-json, libpng)" ${PROJECT_IS_TOP_LEVEL})
option(CUBIST_VULKAN "Build the Vulkan compute path" ${PROJECT_IS_TOP_LEVEL})
option(CUBIST_PREVIEW "Build the GLFW preview window (needs GLFW)" ${PROJECT_IS_TOP_LEVEL})
option(CUBIST_TESTS "Build the test suites" ${PROJECT_IS_TOP_LEVEL})
option(CUBIST_PYTHON "Build the Python module (needs pybind11, numpy)" ${PROJECT_IS_TOP_LEVEL})
option(CUBIST_INSTALL "Install the library, its headers and CMake package" ${PROJECT_IS_TOP_LEVEL})
option(CUBIST_NATIVE "Tune for this machine's processor (-march=native)" OFF)
option(CUBIST_WERROR "Treat warnings as errors" OFF)
# Address and undefined-behaviour sanitizers on everything this build compiles (tools/test.sh
# runs the suites in such a build too); float-cast-overflow is not in GCC's `undefined`.
option(CUBIST_SANITIZE "Build with -fsanitize=address,undefined,float-cast-overflow" OFF)
# libFuzzer harnesses of the readers (fuzz/, clang only; tools/fuzz.sh builds and runs them):
# everything compiled with the fuzzer's coverage and the sanitizers.
option(CUBIST_FUZZ "Build the libFuzzer harnesses in fuzz/ (needs clang)" OFF)
if(CUBIST_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(CUBIST_SANITIZE OR CUBIST_FUZZ)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
if(CUBIST_SANITIZE)
  # Programs that open modules (the Vulkan drivers) link this so that the modules stay loaded
  # until LeakSanitizer has looked (cmake/sanitizer/keep_modules_loaded.c says why). The source
  # is compiled into each such program, never into an archive, and the link exports its dlclose.
  add_library(cubist_keep_modules_loaded INTERFACE)
  target_sources(cubist_keep_modules_loaded INTERFACE
                 $<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:${CMAKE_CURRENT_SOURCE_DIR}/cmake/sanitizer/keep_modules_loaded.c>)
  target_link_options(cubist_keep_modules_loaded INTERFACE -Wl,--export-dynamic-symbol=dlclose)
endif()
if(CUBIST_CLI AND NOT CUBIST_VULKAN)
  message(STATUS "cubist: the command without the Vulkan path (CUBIST_VULKAN=OFF)")
endif()

include(cmake/core.cmake)
if(CUBIST_VULKAN)
  include(cmake/vulkan.cmake)
endif()
if(CUBIST_CLI)
  include(cmake/cli.cmake)
endif()
if(CUBIST_PYTHON)
  add_subdirectory(python)
  add_subdirectory(blender)
endif()
if(CUBIST_INSTALL)
  include(cmake/install.cmake)
endif()
if(CUBIST_TESTS)
  if(NOT CUBIST_CLI)
    message(FATAL_ERROR "CUBIST_TESTS needs CUBIST_CLI (the command-line suites run it)")
  endif()
  include(CTest)
  add_subdirectory(tests)
endif()
if(CUBIST_FUZZ)
  add_subdirectory(fuzz)
endif()
