# The Vulkan compute path (host/, shaders/). Shaders are compiled to SPIR-V at build time and
# embedded in the binary as uint32_t arrays: there are no shader files to find at run time.
find_package(Vulkan REQUIRED)  # headers; the loader itself is opened at run time by volk
find_file(VOLK_SOURCE volk.c PATHS /usr/include REQUIRED)  # Debian: libvulkan-volk-dev
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)  # Debian: glslang-tools
set(shader_dir ${PROJECT_SOURCE_DIR}/shaders)
set(shader_out ${PROJECT_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${shader_out})
set(shader_headers)
foreach(kernel local_step rhs svd_test admm_test)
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
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 -I${shader_dir} --vn render_${stage}_spirv
            -o ${shader_out}/render_${stage}.spv.h ${shader_dir}/render.${stage}
    DEPENDS ${shader_dir}/render.${stage} ${shader_dir}/layout.h
    COMMENT "glslang: render.${stage}")
  list(APPEND shader_headers ${shader_out}/render_${stage}.spv.h)
endforeach()
add_custom_target(cubist_shaders DEPENDS ${shader_headers})

# The compute backend (host/compute/): device choice, buffers, kernels, the VulkanBackend.
add_library(cubist_vulkan STATIC
  ${VOLK_SOURCE}
  host/compute/vulkan_backend.cpp
  host/compute/vulkan_chunks.cpp
  host/compute/vulkan_buffer.cpp
  host/compute/vulkan_context.cpp
  host/compute/vulkan_error.cpp
  host/compute/gpu_layout.cpp
  host/compute/vulkan_kernel.cpp
)
add_dependencies(cubist_vulkan cubist_shaders)
target_include_directories(cubist_vulkan PUBLIC host/compute shaders ${shader_out})
target_compile_definitions(cubist_vulkan PUBLIC VK_NO_PROTOTYPES CUBIST_HAVE_VULKAN)
target_link_libraries(cubist_vulkan PUBLIC cubist_internal Vulkan::Headers ${CMAKE_DL_LIBS})
set_source_files_properties(${VOLK_SOURCE} PROPERTIES LANGUAGE C)
# The project's warnings (volk, C, is not ours); {sType} initialisers zero the rest of a Vulkan
# struct on purpose.
target_link_libraries(cubist_vulkan PRIVATE cubist_warnings)
target_compile_options(cubist_vulkan PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wno-missing-field-initializers>)

# Sanitizer builds: the drivers stay loaded until exit, so that LeakSanitizer sees what they keep.
if(TARGET cubist_keep_modules_loaded)
  target_link_libraries(cubist_vulkan INTERFACE cubist_keep_modules_loaded)
endif()

# Drawing (host/render/): the offscreen mesh renderer, on a compute context of its own.
add_library(cubist_render STATIC host/render/vulkan_render.cpp)
target_include_directories(cubist_render PUBLIC host/render)
target_link_libraries(cubist_render PUBLIC cubist_vulkan PRIVATE cubist_warnings)
target_compile_options(cubist_render PRIVATE -Wno-missing-field-initializers)

# The preview window is optional: without GLFW (Debian: libglfw3-dev) the rest builds and
# `cubist preview` says why it has no window.
if(CUBIST_PREVIEW)
  find_package(glfw3 3.3 QUIET)
endif()
if(CUBIST_PREVIEW AND glfw3_FOUND)
  # Only GLFW's header is built against: the library is opened when a window is first asked
  # for (host/render/glfw_library.h says why).
  add_library(cubist_preview STATIC host/render/vulkan_window.cpp host/render/glfw_library.cpp)
  target_include_directories(cubist_preview PUBLIC $<TARGET_PROPERTY:glfw,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(cubist_preview PUBLIC cubist_render ${CMAKE_DL_LIBS})
  target_compile_definitions(cubist_preview PUBLIC CUBIST_HAVE_PREVIEW)
  target_link_libraries(cubist_preview PRIVATE cubist_warnings)
  target_compile_options(cubist_preview PRIVATE -Wno-missing-field-initializers)
  message(STATUS "cubist preview: with GLFW ${glfw3_VERSION}")
else()
  message(STATUS "cubist preview: without a window (no GLFW found or CUBIST_PREVIEW=OFF)")
endif()
