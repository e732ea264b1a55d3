// Writes the seed corpora of the harnesses into DIR/<harness>/: cubist's own sample meshes in
// every format (with the OBJ, PLY and OFF features the readers handle), and control files.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cubist/mesh_io.h"
#include "cubist/sample_meshes.h"

using namespace cubist;

namespace {

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Binary PLY in either byte order: float positions, a uchar colour, an int-indexed face list.
std::string binary_ply(const TriangleMesh& m, bool big_endian) {
  std::string out =
      std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\ncomment seed\nelement vertex " + std::to_string(m.V.rows()) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face " +
      std::to_string(m.F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  auto put = [&](const auto& value) {
    const char* raw = reinterpret_cast<const char*>(&value);
    for (size_t k = 0; k < sizeof value; ++k) out.push_back(raw[big_endian ? sizeof value - 1 - k : k]);
  };
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    for (int c = 0; c < 3; ++c) put(static_cast<float>(m.V(i, c)));
    put(static_cast<unsigned char>(i % 256));
  }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    put(static_cast<unsigned char>(3));
    for (int c = 0; c < 3; ++c) put(static_cast<int>(m.F(f, c)));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  for (const MeshFormat format : file_formats()) std::filesystem::create_directories(dir / format_info(format).name);
  std::filesystem::create_directories(dir / "controls");
  const TriangleMesh meshes[] = {icosphere(0), torus(6, 4), grid(2)};
  int k = 0;
  for (const TriangleMesh& m : meshes) {
    const MeshFile file = make_mesh_file(m.V, m.F);
    // Not .gltf: its buffer would land beside it in the corpus as an input of its own.
    for (const MeshFormat format : file_formats())
      if (format != MeshFormat::gltf) {
        const std::string name = format_info(format).name;
        write_mesh((dir / name / ("sample" + std::to_string(k) + "." + name)).string(), file, m.V);
      }
    write_text(dir / "ply" / ("binary" + std::to_string(k) + ".ply"), binary_ply(m, false));
    write_text(dir / "ply" / ("big_endian" + std::to_string(k) + ".ply"), binary_ply(m, true));
    ++k;
  }
  write_text(dir / "obj" / "features.obj",
             "# comment\nmtllib m.mtl\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\nv 0.5 0.5 "
             "1 0 0 0\n"
             "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 -1\nvn 0 0 1\ng base\nusemtl a\ns 1\nf 1/1/1 4/2/1 3/3/1 2/1/1\n"
             "f -5//2 -4//2 -1//2\nf 2/2 3/3 5/1\nf 3 4 5\nf 4 1 5\nl 1 2\n");
  write_text(
      dir / "off" / "features.off",
      "COFF\n# comment\n5 3 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 1 1 1 1\n"
      "0.5 0.5 1 0 0 0 0\n4 0 1 2 3\n3 0 1 4\n3 2 3 4\n");
  write_text(
      dir / "ply" / "features.ply",
      "ply\nformat ascii 1.0\ncomment seed\nelement vertex 4\nproperty double x\nproperty double y\n"
      "property double z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty int quality\n"
      "element face 2\nproperty list uchar int vertex_indices\nelement extra 1\nproperty short "
      "s\nend_header\n"
      "0 0 0 0 0 1 3\n1 0 0 0 0 1 2\n1 1 0 0 0 1 1\n0 1 0 0 0 1 0\n3 0 1 2\n3 0 2 3\n7\n");
  write_text(
      dir / "stl" / "ascii.stl",
      "solid seed part\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 1 1 0\n"
      " endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 1 0\n"
      "  vertex 0 1 0.5\n endloop\nendfacet\nendsolid seed part\n");
  // A .gltf with its buffer inline (a fuzzer's input is one file): a triangle with normals, under
  // a node that moves, turns and scales it.
  write_text(
      dir / "gltf" / "triangle.gltf",
      R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
      R"("nodes":[{"mesh":0,"translation":[1,2,3],"rotation":[0,0.6,0,0.8],"scale":[2,2,2]}],)"
      R"("meshes":[{"name":"tri","primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"mode":4}]}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
      R"({"bufferView":0,"byteOffset":36,"componentType":5126,"count":3,"type":"VEC3"}],)"
      R"("bufferViews":[{"buffer":0,"byteLength":72}],"buffers":[{"byteLength":72,"uri":)"
      R"("data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/)"
      R"(AAAAAAAAAAAAAIA/AAAAAAAAAAAAAIA/"}]})"
      "\n");
  write_text(dir / "controls" / "lambda.txt", "0.1\n0.2 # comment\n0.3\n0.4\n");
  write_text(dir / "controls" / "pins.txt", "0\n1 0.5 0.25 -1\n# comment\n3 0 0 2\n");
  write_text(dir / "controls" / "orientations.txt", "10 20 30\n0 0 0\n45 0 0\n0 90 -180\n");
  write_text(dir / "controls" / "style.txt", "1 0 0\n0 1 0\n0 0 1 2\n1 1 1 1.5\n");
  return 0;
}
