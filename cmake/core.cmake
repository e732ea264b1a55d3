# The core library, target cubist_core, exported as cubist::cubist (libcubist.a or .so): what
# it needs and nothing else. Its public headers are include/cubist/; src/ is private.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# METIS orders large factorisations (Debian ships no CMake package for it).
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
# meshoptimizer simplifies meshes for the coarse levels (Debian: libmeshoptimizer-dev).
find_library(MESHOPTIMIZER_LIBRARY meshoptimizer REQUIRED)
# glTF reading and writing (Debian: libtinygltf-dev, which builds on nlohmann-json3-dev).
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)

add_library(cubist_warnings INTERFACE)
target_compile_options(cubist_warnings INTERFACE
                       $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion
                       -Wno-psabi  # Lanes are passed by value only between inline functions
                       $<$<BOOL:${CUBIST_WERROR}>:-Werror>>)

# How cubist's own code is compiled; never passed on to a consumer of the package.
add_library(cubist_build_flags INTERFACE)
# -fno-math-errno: sqrt becomes one instruction (and vectorises); nothing here reads errno.
# -ffp-contract=off: a * b + c stays two roundings where a kernel is compiled for a processor
# with fused multiply-add (the AVX-512 one, -march=native), so that every kernel and machine
# gives the same bits as the baseline x86-64 build.
target_compile_options(cubist_build_flags INTERFACE -Wno-psabi -fno-math-errno -ffp-contract=off
                       $<$<BOOL:${CUBIST_NATIVE}>:-march=native>)
target_compile_definitions(cubist_build_flags INTERFACE EIGEN_NO_DEBUG)

configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/include/cubist/version.h @ONLY)

# The file formats of the registry (src/io/mesh_formats.cpp), for what CMake builds per format (a
# fuzzer each); test_io checks that the two lists agree.
set(CUBIST_MESH_FILE_FORMATS obj off ply stl gltf glb)

add_library(cubist_core
  src/solver/anderson.cpp
  src/io/atomic_file.cpp
  src/geometry/coarsen.cpp
  src/geometry/cotmatrix.cpp
  src/solver/energy.cpp
  src/util/error.cpp
  src/solver/global_step.cpp
  src/solver/supernodal_factor.cpp
  src/solver/supernodal_factorise.cpp
  src/io/gltf_read.cpp
  src/io/gltf_prepass.cpp
  src/io/confined_path.cpp
  src/io/gltf_accessors.cpp
  src/io/gltf_write.cpp
  src/io/gltf_format.cpp
  src/geometry/edge_weights.cpp
  src/geometry/lambda_field.cpp
  src/solver/local_step.cpp
  src/geometry/mesh.cpp
  src/io/mesh_formats.cpp
  src/io/mesh_io.cpp
  src/io/off_io.cpp
  src/solver/mesh_stylizer.cpp
  src/io/obj_io.cpp
  src/io/text_reader.cpp
  src/io/ply_io.cpp
  src/io/ply_write.cpp
  src/geometry/polyhedral_style.cpp
  src/geometry/sample_meshes.cpp
  src/geometry/spokes_and_rims.cpp
  src/io/stl_io.cpp
  src/io/surface_stash.cpp
  src/solver/step_backend.cpp
  src/solver/stylize_options.cpp
  src/solver/stylizer.cpp
  src/solver/stylizer_engine.cpp
  src/solver/stylizer_levels.cpp
  src/solver/stylizer_interaction.cpp
  src/io/control_files.cpp
  src/solver/iteration_fields.cpp
  src/geometry/subdivide.cpp
  src/geometry/vertex_geometry.cpp
  src/geometry/vertex_renumbering.cpp
  src/geometry/weld.cpp
)
add_library(cubist::cubist ALIAS cubist_core)
file(GLOB cubist_public_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/cubist/*.h)
target_sources(cubist_core PUBLIC FILE_SET HEADERS
  BASE_DIRS ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include
  FILES ${cubist_public_headers} ${PROJECT_BINARY_DIR}/include/cubist/version.h)
set_target_properties(cubist_core PROPERTIES
  OUTPUT_NAME cubist EXPORT_NAME cubist POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_compile_features(cubist_core PUBLIC cxx_std_20)
target_include_directories(cubist_core PRIVATE src ${METIS_INCLUDE_DIR})
target_link_libraries(cubist_core
  PUBLIC Eigen3::Eigen
  PRIVATE OpenMP::OpenMP_CXX ${METIS_LIBRARY} ${MESHOPTIMIZER_LIBRARY} TinyGLTF::TinyGLTF
          $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>  # header-only: nothing to pass on
          $<BUILD_INTERFACE:cubist_build_flags> $<BUILD_INTERFACE:cubist_warnings>)

# What cubist's own command, tests, fuzzers, GPU path and Python module build against: the
# library with its private headers and its build flags.
add_library(cubist_internal INTERFACE)
target_include_directories(cubist_internal INTERFACE src)
target_link_libraries(cubist_internal INTERFACE cubist_core cubist_build_flags OpenMP::OpenMP_CXX)
