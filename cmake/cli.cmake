# The cubist command (app/), with what only it needs.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(PNG REQUIRED)  # cubist render

add_executable(cubist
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
target_link_libraries(cubist PRIVATE cubist_internal CLI11::CLI11 nlohmann_json::nlohmann_json PNG::PNG
                      cubist_warnings $<$<BOOL:${CUBIST_VULKAN}>:cubist_render>
                      $<$<TARGET_EXISTS:cubist_preview>:cubist_preview>)
# Third-party meshes and the authors' results live beside the source tree, never in it: `cubist
# bench` looks there unless --shared says otherwise, wherever it is run from.
set(CUBIST_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder with meshes/ and reference/")
target_compile_definitions(cubist PRIVATE CUBIST_VERSION="${PROJECT_VERSION}"
                           CUBIST_SHARED_DIR="${CUBIST_SHARED_DIR}")
