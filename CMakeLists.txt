cmake_minimum_required(VERSION 3.25)
project(cubist VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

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

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
# METIS orders large factorisations (Debian ships no CMake package for it).
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
# meshoptimizer simplifies meshes for the coarse levels (Debian: libmeshoptimizer-dev).
find_library(MESHOPTIMIZER_LIBRARY meshoptimizer REQUIRED)
find_package(PNG REQUIRED)  # cubist render

add_library(cubist_warnings INTERFACE)
target_compile_options(cubist_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion
                       -Wno-psabi  # Lanes are passed by value only between inline functions
                       $<$<BOOL:${CUBIST_WERROR}>:-Werror>)

add_library(cubist_core
  src/anderson.cpp
  src/atomic_file.cpp
  src/coarsen.cpp
  src/cotmatrix.cpp
  src/energy.cpp
  src/error.cpp
  src/global_step.cpp
  src/intrinsic_delaunay.cpp
  src/lambda_field.cpp
  src/local_step.cpp
  src/mesh.cpp
  src/mesh_io.cpp
  src/obj_io.cpp
  src/text_reader.cpp
  src/ply_io.cpp
  src/ply_write.cpp
  src/polyhedral_style.cpp
  src/sample_meshes.cpp
  src/spokes_and_rims.cpp
  src/stl_io.cpp
  src/step_backend.cpp
  src/stylizer.cpp
  src/stylizer_levels.cpp
  src/subdivide.cpp
  src/vertex_geometry.cpp
  src/weld.cpp
)
target_include_directories(cubist_core PUBLIC src PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(cubist_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX ${METIS_LIBRARY} ${MESHOPTIMIZER_LIBRARY}
                      PRIVATE cubist_warnings)
# -fno-math-errno: sqrt becomes one instruction (and vectorises); nothing here reads errno.
target_compile_options(cubist_core PUBLIC -Wno-psabi -fno-math-errno)
target_compile_definitions(cubist_core PUBLIC EIGEN_NO_DEBUG)
if(CUBIST_NATIVE)
  target_compile_options(cubist_core PUBLIC -march=native)
endif()

# The Vulkan compute path (host/, shaders/). Shaders are compiled to SPIR-V at build time and
# embedded in the binary as uint32_t arrays: there are no shader files to find at run time.
option(CUBIST_VULKAN "Build the Vulkan compute path" ON)
if(CUBIST_VULKAN)
  find_package(Vulkan REQUIRED)  # headers; the loader itself is opened at run time by volk
  find_file(VOLK_SOURCE volk.c PATHS /usr/include REQUIRED)  # Debian: libvulkan-volk-dev
  find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)  # Debian: glslang-tools
  set(shader_dir ${PROJECT_SOURCE_DIR}/shaders)
  set(shader_out ${PROJECT_BINARY_DIR}/shaders)
  file(MAKE_DIRECTORY ${shader_out})
  set(shader_headers)
  foreach(kernel local_step rhs svd_test)
    add_custom_command(
      OUTPUT ${shader_out}/${kernel}.spv.h
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 -I${shader_dir}
              --vn ${kernel}_spirv -o ${shader_out}/${kernel}.spv.h ${shader_dir}/${kernel}.comp
      DEPENDS ${shader_dir}/${kernel}.comp ${shader_dir}/layout.h ${shader_dir}/svd3.glsl
              ${shader_dir}/admm.glsl
      COMMENT "glslang: ${kernel}.comp")
    list(APPEND shader_headers ${shader_out}/${kernel}.spv.h)
  endforeach()
  foreach(stage vert frag)  # the offscreen renderer's two stages
    add_custom_command(
      OUTPUT ${shader_out}/render_${stage}.spv.h
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 --vn render_${stage}_spirv
              -o ${shader_out}/render_${stage}.spv.h ${shader_dir}/render.${stage}
      DEPENDS ${shader_dir}/render.${stage}
      COMMENT "glslang: render.${stage}")
    list(APPEND shader_headers ${shader_out}/render_${stage}.spv.h)
  endforeach()
  add_custom_target(cubist_shaders DEPENDS ${shader_headers})

  add_library(cubist_vulkan
    ${VOLK_SOURCE}
    host/vulkan_backend.cpp
    host/vulkan_chunks.cpp
    host/vulkan_buffer.cpp
    host/vulkan_context.cpp
    host/vulkan_error.cpp
    host/vulkan_kernel.cpp
    host/vulkan_render.cpp
  )
  add_dependencies(cubist_vulkan cubist_shaders)
  target_include_directories(cubist_vulkan PUBLIC host shaders ${shader_out})
  target_compile_definitions(cubist_vulkan PUBLIC VK_NO_PROTOTYPES CUBIST_HAVE_VULKAN)
  target_link_libraries(cubist_vulkan PUBLIC cubist_core Vulkan::Headers ${CMAKE_DL_LIBS})
  set_source_files_properties(${VOLK_SOURCE} PROPERTIES LANGUAGE C)
  # {sType} initialisers zero the rest of a Vulkan struct on purpose.
  target_compile_options(cubist_vulkan PRIVATE
                         $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wshadow -Wno-missing-field-initializers>)

  # The preview window is optional: without GLFW (Debian: libglfw3-dev) the rest builds and
  # `cubist preview` says why it has no window.
  option(CUBIST_PREVIEW "Build the GLFW preview window (needs GLFW)" ON)
  if(CUBIST_PREVIEW)
    find_package(glfw3 3.3 QUIET)
  endif()
  if(CUBIST_PREVIEW AND glfw3_FOUND)
    add_library(cubist_preview host/vulkan_window.cpp)
    target_link_libraries(cubist_preview PUBLIC cubist_vulkan glfw)
    target_compile_definitions(cubist_preview PUBLIC CUBIST_HAVE_PREVIEW)
    target_compile_options(cubist_preview PRIVATE -Wall -Wextra -Wshadow -Wno-missing-field-initializers)
    message(STATUS "cubist preview: with GLFW ${glfw3_VERSION}")
  else()
    message(STATUS "cubist preview: without a window (no GLFW found or CUBIST_PREVIEW=OFF)")
  endif()
endif()

add_executable(cubist
  tools/cubist.cpp
  tools/commands.cpp
  tools/report.cpp
  tools/bench.cpp
  tools/weights_study.cpp
  tools/material_files.cpp
  tools/backend_choice.cpp
  tools/stylize_inputs.cpp
  tools/png_writer.cpp
  tools/render_command.cpp
  tools/preview.cpp
)
target_link_libraries(cubist PRIVATE cubist_core CLI11::CLI11 nlohmann_json::nlohmann_json PNG::PNG cubist_warnings
                      $<$<BOOL:${CUBIST_VULKAN}>:cubist_vulkan> $<$<TARGET_EXISTS:cubist_preview>:cubist_preview>)
target_compile_definitions(cubist PRIVATE CUBIST_VERSION="${PROJECT_VERSION}")

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

if(CUBIST_FUZZ)
  add_subdirectory(fuzz)
endif()
