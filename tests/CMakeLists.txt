find_package(doctest REQUIRED)

# Third-party meshes and the authors' results live beside the repository, never in it; the suites
# that need them skip with a message when the folder is absent.
set(CUBIST_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder with meshes/ and reference/")

add_library(cubist_test_main OBJECT test_main.cpp)
target_link_libraries(cubist_test_main PUBLIC doctest::doctest)

foreach(suite svd geometry solver io cli reference)
  add_executable(test_${suite} test_${suite}.cpp)
  target_link_libraries(test_${suite} PRIVATE cubist_core cubist_test_main nlohmann_json::nlohmann_json
                        cubist_warnings)
  target_compile_definitions(test_${suite} PRIVATE
    CUBIST_SHARED_DIR="${CUBIST_SHARED_DIR}"
    CUBIST_EXE="$<TARGET_FILE:cubist>")
  add_test(NAME ${suite} COMMAND test_${suite})
endforeach()
add_dependencies(test_cli cubist)
add_dependencies(test_reference cubist)
set_tests_properties(reference PROPERTIES TIMEOUT 1800)
