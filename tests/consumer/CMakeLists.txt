# A project outside cubist that uses it as a user would: find_package against an installed
# prefix (CMAKE_PREFIX_PATH), or add_subdirectory of the source tree (-DCUBIST_SOURCE_DIR=...).
cmake_minimum_required(VERSION 3.25)
project(cubist_consumer LANGUAGES CXX)

if(CUBIST_SOURCE_DIR)
  add_subdirectory(${CUBIST_SOURCE_DIR} cubist)
  foreach(option CUBIST_CLI CUBIST_VULKAN CUBIST_TESTS CUBIST_PYTHON CUBIST_INSTALL)
    if(${option})
      message(FATAL_ERROR "${option} is on in a subproject build")
    endif()
  endforeach()
else()
  find_package(cubist 0.1 CONFIG REQUIRED)
endif()

add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE cubist::cubist)
