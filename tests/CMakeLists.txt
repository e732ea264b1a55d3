find_package(doctest REQUIRED)

# CUBIST_SHARED_DIR (cmake/cli.cmake): the suites that need the third-party meshes skip with a
# message when the folder is absent, and fail under CI=true.

add_library(cubist_test_main OBJECT test_main.cpp)
target_link_libraries(cubist_test_main PUBLIC doctest::doctest)

foreach(suite svd geometry local_step global_step stylizer vertex_order acceleration weights weld style io ply attributes stl gltf hostile cli cli_controls reference)
  add_executable(test_${suite} test_${suite}.cpp)
  target_link_libraries(test_${suite} PRIVATE cubist_internal cubist_test_main nlohmann_json::nlohmann_json
                        cubist_warnings)
  target_compile_definitions(test_${suite} PRIVATE
    CUBIST_SHARED_DIR="${CUBIST_SHARED_DIR}"
    CUBIST_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz_regressions"
    CUBIST_EXE="$<TARGET_FILE:cubist>")
  add_test(NAME ${suite} COMMAND test_${suite})
  set_tests_properties(${suite} PROPERTIES SKIP_RETURN_CODE 77)  # tests/skip.h
endforeach()
list(JOIN CUBIST_MESH_FILE_FORMATS " " cmake_formats)
target_compile_definitions(test_io PRIVATE CUBIST_MESH_FILE_FORMATS="${cmake_formats}")
# A suite on the Vulkan device (lavapipe in CI), linked with `library` and any further targets.
function(cubist_vulkan_suite suite library)
  add_executable(test_${suite} test_${suite}.cpp)
  target_link_libraries(test_${suite} PRIVATE ${library} cubist_test_main cubist_warnings ${ARGN})
  target_compile_definitions(test_${suite} PRIVATE
    CUBIST_SHARED_DIR="${CUBIST_SHARED_DIR}"
    CUBIST_EXE="$<TARGET_FILE:cubist>")
  target_compile_options(test_${suite} PRIVATE -Wno-missing-field-initializers)
  add_test(NAME ${suite} COMMAND test_${suite})
  set_tests_properties(${suite} PROPERTIES SKIP_RETURN_CODE 77)
  add_dependencies(test_${suite} cubist)
endfunction()
if(CUBIST_VULKAN)
  cubist_vulkan_suite(vulkan cubist_vulkan nlohmann_json::nlohmann_json)
  set_tests_properties(vulkan PROPERTIES TIMEOUT 1800)
  cubist_vulkan_suite(vulkan_admm cubist_vulkan)
  cubist_vulkan_suite(vulkan_render cubist_render)
endif()
if(TARGET cubist_preview)
  add_executable(test_preview test_preview.cpp)
  target_link_libraries(test_preview PRIVATE cubist_internal cubist_test_main cubist_warnings PNG::PNG)
  target_compile_definitions(test_preview PRIVATE CUBIST_SHARED_DIR="${CUBIST_SHARED_DIR}" CUBIST_EXE="$<TARGET_FILE:cubist>")
  add_test(NAME preview COMMAND test_preview)
  set_tests_properties(preview PROPERTIES SKIP_RETURN_CODE 77)
  add_dependencies(test_preview cubist)
  add_executable(test_preview_hands test_preview_hands.cpp)
  target_link_libraries(test_preview_hands PRIVATE cubist_internal cubist_render cubist_test_main cubist_warnings)
  target_compile_definitions(test_preview_hands PRIVATE CUBIST_SHARED_DIR="${CUBIST_SHARED_DIR}" CUBIST_EXE="$<TARGET_FILE:cubist>")
  add_test(NAME preview_hands COMMAND test_preview_hands)
  set_tests_properties(preview_hands PROPERTIES SKIP_RETURN_CODE 77)
  add_dependencies(test_preview_hands cubist)
endif()
add_dependencies(test_cli cubist)
add_dependencies(test_cli_controls cubist)
add_dependencies(test_ply cubist)
add_dependencies(test_stl cubist)
add_dependencies(test_gltf cubist)
add_dependencies(test_hostile cubist)
add_dependencies(test_attributes cubist)
target_link_libraries(test_gltf PRIVATE TinyGLTF::TinyGLTF)
add_dependencies(test_reference cubist)
set_tests_properties(reference PROPERTIES TIMEOUT 1800)
# src/'s folders keep their layers (solver/ and io/ over geometry/ over util/).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR})
# No program or module of the build loads a library from the folder it is run in (a model's).
if(TARGET cubist_python)
  set(runpath_modules $<TARGET_FILE:cubist_python>)
endif()
add_test(NAME runpath COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_runpath.py
         ${runpath_modules} --run $<TARGET_FILE:cubist> $<TARGET_FILE:cubist_engine>)
# cubist as another project uses it: installed and found with find_package, and as a
# subproject. (Not in sanitizer builds: the consumer is built without the sanitizers' runtime.)
if(CUBIST_INSTALL AND NOT CUBIST_SANITIZE AND NOT CUBIST_FUZZ)
  set(consumer_run -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  if(CUBIST_PYTHON)
    set(installed_python -DPYTHON=${CUBIST_PYTHON_EXECUTABLE} -DPYTHON_DIR=${CUBIST_PYTHON_INSTALL_DIR})
  endif()
  if(TARGET cubist)
    set(installed_command -DINSTALLED_COMMAND=ON)
  endif()
  add_test(NAME package COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package ${installed_python} ${installed_command} ${consumer_run})
  add_test(NAME subproject COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/subproject -DSUBPROJECT=${PROJECT_SOURCE_DIR} ${consumer_run})
  set_tests_properties(package subproject PROPERTIES TIMEOUT 900)
endif()
if(CUBIST_PYTHON)
  # The module in the build tree, against the command and on its own (python3-pytest).
  add_test(NAME python COMMAND ${CUBIST_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
           --ignore=${CMAKE_CURRENT_SOURCE_DIR}/python/test_batch.py ${CMAKE_CURRENT_SOURCE_DIR}/python)
  # cubist.batch on Dask clusters of this machine (python3-distributed), and `pip install .`.
  add_test(NAME batch COMMAND ${CUBIST_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/python/test_batch.py)
  add_test(NAME pip_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/pip_install.sh ${PROJECT_SOURCE_DIR}
           ${CUBIST_PYTHON_EXECUTABLE})
  set_tests_properties(batch pip_install PROPERTIES TIMEOUT 1200)
  set_tests_properties(python batch PROPERTIES ENVIRONMENT
                       "PYTHONPATH=${PROJECT_BINARY_DIR}/python;CUBIST_EXE=$<TARGET_FILE:cubist>")
  # The Blender add-on from its zip, in Debian's blender (whose Python is the module's).
  add_test(NAME blender COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender/run.sh ${PROJECT_BINARY_DIR}/cubist_blender.zip)
  set_tests_properties(blender PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
if(TARGET cubist_keep_modules_loaded)
  # The sanitizer build's leak checks against a module that keeps process-lifetime data, as the
  # Vulkan drivers do: clean with the programs' dlclose, reported without it.
  add_library(module_with_process_data MODULE sanitizer/module_with_process_data.c)
  foreach(variant kept plain)
    add_executable(unload_module_${variant} sanitizer/unload_module.c)
    target_link_libraries(unload_module_${variant} PRIVATE ${CMAKE_DL_LIBS})
    add_test(NAME leak_check_${variant}_module
             COMMAND unload_module_${variant} $<TARGET_FILE:module_with_process_data>)
  endforeach()
  target_link_libraries(unload_module_kept PRIVATE cubist_keep_modules_loaded)
  set_tests_properties(leak_check_kept_module PROPERTIES FAIL_REGULAR_EXPRESSION "LeakSanitizer")
  set_tests_properties(leak_check_plain_module PROPERTIES
                       PASS_REGULAR_EXPRESSION "LeakSanitizer: detected memory leaks.*128 byte")
endif()
