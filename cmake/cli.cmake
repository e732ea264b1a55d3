# The cubist command (app/), with what only it needs.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(PNG REQUIRED)  # cubist render

include(GNUInstallDirs)

# The solver program, cubist-engine, under libexec/cubist/ in the build tree as in the install;
# `cubist` (app/launcher.c, libc only) sets its environment and starts it.
add_executable(cubist_engine
  app/cubist.cpp
  app/solver_options.cpp
  app/commands.cpp
  app/report.cpp
  app/bench.cpp
  app/bench_large.cpp
  app/bench_backends.cpp
  app/weights_study.cpp
  app/solve_study.cpp
  app/material_files.cpp
  app/backend_choice.cpp
  app/stylize_inputs.cpp
  app/png_writer.cpp
  app/render_command.cpp
  app/preview.cpp
  app/preview_solver.cpp
  app/preview_controls.cpp
  app/preview_timeline.cpp
  # The window's input, only where there is a window (GLFW's key and button codes).
  $<$<TARGET_EXISTS:cubist_preview>:app/preview_input.cpp>
  app/preview_picking.cpp
  $<$<TARGET_EXISTS:cubist_preview>:app/preview_script.cpp>
  $<$<TARGET_EXISTS:cubist_preview>:app/preview_shown.cpp>
)
set_target_properties(cubist_engine PROPERTIES OUTPUT_NAME cubist-engine
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/libexec/cubist)
target_link_libraries(cubist_engine PRIVATE cubist_internal CLI11::CLI11 nlohmann_json::nlohmann_json PNG::PNG
                      cubist_warnings $<$<BOOL:${CUBIST_VULKAN}>:cubist_render>
                      $<$<TARGET_EXISTS:cubist_preview>:cubist_preview>)
# Third-party meshes and the authors' results live beside the source tree, never in it: `cubist
# bench` looks there unless --shared says otherwise, wherever it is run from.
set(CUBIST_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder with meshes/ and reference/")
target_compile_definitions(cubist_engine PRIVATE CUBIST_VERSION="${PROJECT_VERSION}"
                           CUBIST_SHARED_DIR="${CUBIST_SHARED_DIR}")

# Where the launcher looks for the engine, relative to its own folder: first as installed (the
# install's bin and libexec folders as configured), then as in the build tree.
set(CUBIST_ENGINE_LIBEXEC_DIR ${CMAKE_INSTALL_LIBEXECDIR}/cubist)
file(RELATIVE_PATH engine_installed ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBEXECDIR}/cubist/cubist-engine)
add_executable(cubist app/launcher.c)
target_compile_definitions(cubist PRIVATE CUBIST_ENGINE_INSTALLED="${engine_installed}"
                           CUBIST_ENGINE_BUILT="libexec/cubist/cubist-engine")
target_compile_options(cubist PRIVATE -Wall -Wextra $<$<BOOL:${CUBIST_WERROR}>:-Werror>)
# Linked statically (position-independent, so still placed at random) where libc's archive is
# there: it then starts without the dynamic loader, in 0.7 ms instead of 1.4 ms on the 2-core
# machine. Not under the sanitizers, whose runtime is a shared library.
if(NOT CUBIST_SANITIZE AND NOT CUBIST_FUZZ)
  set_target_properties(cubist PROPERTIES POSITION_INDEPENDENT_CODE ON)
  include(CheckCSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -static-pie)
  check_c_source_compiles("int main(void) { return 0; }" CUBIST_STATIC_LIBC)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(CUBIST_STATIC_LIBC)
    target_link_options(cubist PRIVATE -static-pie)
  endif()
endif()
add_dependencies(cubist cubist_engine)  # building the command builds what it starts
