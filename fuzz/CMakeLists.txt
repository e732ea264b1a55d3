# One harness per reader: OBJ, OFF, PLY, STL, glTF (binary and JSON), and the library's control files
# (cubist/control_files.h: per-vertex lambda, pins, orientations, style polyhedra). Each checks what its reader promises.
foreach(format ${CUBIST_MESH_FILE_FORMATS})
  add_executable(fuzz_${format} fuzz_mesh.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE CUBIST_FUZZ_EXTENSION=".${format}")
  target_link_libraries(fuzz_${format} PRIVATE cubist_internal cubist_warnings)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
endforeach()

add_executable(fuzz_controls fuzz_controls.cpp)
target_link_libraries(fuzz_controls PRIVATE cubist_internal cubist_warnings)
target_link_options(fuzz_controls PRIVATE -fsanitize=fuzzer)

# Seed corpora from cubist's own sample meshes, written in every format.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE cubist_internal cubist_warnings)
target_link_options(fuzz_seeds PRIVATE -fsanitize=fuzzer-no-link)

# glTF built from the fuzzer's choices (well-formed JSON, edge values), so that mutations reach
# the reader's checks rather than the JSON parser's.
add_executable(fuzz_gltf_structure fuzz_gltf_structure.cpp)
target_link_libraries(fuzz_gltf_structure PRIVATE cubist_internal nlohmann_json::nlohmann_json cubist_warnings)
target_link_options(fuzz_gltf_structure PRIVATE -fsanitize=fuzzer)
