// glTF 2.0: a file of two primitives split at a seam, with UVs, a texture, tangents and a node
// transform, stylized and written back as .gltf and .glb keeping everything but positions,
// normals and tangents; other formats converted to glTF; bad files refused with one line.
#include <cstring>

#include <doctest/doctest.h>
#include <tiny_gltf.h>

#include "cubist/sample_meshes.h"
#include "cubist/weld.h"
#include "test_files.h"

using namespace cubist;
using cubist::testing::read_text;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;
using cubist::testing::write_text;

namespace {

template <class T>
int add_accessor(tinygltf::Model& model, const std::vector<T>& values, int component_type, int type,
                 int count) {
  tinygltf::Buffer& buffer = model.buffers[0];
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.data.size();
  view.byteLength = values.size() * sizeof(T);
  const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
  buffer.data.insert(buffer.data.end(), bytes, bytes + view.byteLength);
  model.bufferViews.push_back(view);
  tinygltf::Accessor accessor;
  accessor.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
  accessor.componentType = component_type;
  accessor.type = type;
  accessor.count = count;
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

// A sphere cut at z = 0 into two primitives of one mesh, the cut's vertices in both; UVs on
// both, tangents on the upper one, a textured material, and a node that moves, turns and scales.
tinygltf::Model split_sphere() {
  const TriangleMesh sphere = icosphere(2);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.buffers.emplace_back();
  tinygltf::Mesh mesh;
  mesh.name = "ball";
  for (int half = 0; half < 2; ++half) {
    std::vector<int> local(sphere.V.rows(), -1);
    std::vector<float> positions, uvs, tangents;
    std::vector<uint32_t> indices;
    for (Eigen::Index f = 0; f < sphere.F.rows(); ++f) {
      const double z =
          (sphere.V(sphere.F(f, 0), 2) + sphere.V(sphere.F(f, 1), 2) + sphere.V(sphere.F(f, 2), 2)) / 3;
      if ((z > 0) != (half == 0)) continue;
      for (int c = 0; c < 3; ++c) {
        const int v = sphere.F(f, c);
        if (local[v] < 0) {
          local[v] = static_cast<int>(positions.size() / 3);
          for (int k = 0; k < 3; ++k) positions.push_back(static_cast<float>(sphere.V(v, k)));
          uvs.insert(uvs.end(), {static_cast<float>(sphere.V(v, 0)), static_cast<float>(half)});
          tangents.insert(tangents.end(), {1, 0, 0, 1});
        }
        indices.push_back(static_cast<uint32_t>(local[v]));
      }
    }
    const int n = static_cast<int>(positions.size() / 3);
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.attributes["POSITION"] =
        add_accessor(model, positions, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    p.attributes["TEXCOORD_0"] =
        add_accessor(model, uvs, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
    if (half == 0)
      p.attributes["TANGENT"] =
          add_accessor(model, tangents, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, n);
    p.indices = add_accessor(model, indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                             static_cast<int>(indices.size()));
    p.material = 0;
    mesh.primitives.push_back(p);
  }
  model.meshes.push_back(mesh);
  tinygltf::Image image;
  image.uri = "textures/checker.png";
  model.images.push_back(image);
  tinygltf::Texture texture;
  texture.source = 0;
  model.textures.push_back(texture);
  tinygltf::Material material;
  material.name = "checker";
  material.pbrMetallicRoughness.baseColorTexture.index = 0;
  model.materials.push_back(material);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = "placed";
  node.translation = {10, 0, -2};
  node.rotation = {0, 0.38268343236508978, 0, 0.92387953251128674};  // 45 degrees about y
  node.scale = {2, 2, 2};
  model.nodes.push_back(node);
  model.scenes.emplace_back();
  model.scenes[0].nodes = {0};
  model.defaultScene = 0;
  return model;
}

void save(const tinygltf::Model& model, const std::string& path, bool binary) {
  tinygltf::TinyGLTF writer;
  tinygltf::Model copy = model;
  REQUIRE(writer.WriteGltfSceneToFile(&copy, path, false, binary, true, binary));
}

tinygltf::Model load(const std::string& path, bool binary) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  tinygltf::Model model;
  std::string error, warning;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                         : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  INFO(error);
  REQUIRE(ok);
  return model;
}

std::vector<unsigned char> accessor_bytes(const tinygltf::Model& model, int index) {
  const tinygltf::Accessor& a = model.accessors[index];
  const tinygltf::BufferView& view = model.bufferViews[a.bufferView];
  const size_t size =
      a.count * tinygltf::GetComponentSizeInBytes(a.componentType) * tinygltf::GetNumComponentsInType(a.type);
  const unsigned char* first = model.buffers[view.buffer].data.data() + view.byteOffset + a.byteOffset;
  return {first, first + size};
}

}  // namespace

TEST_CASE(
    "glTF: two primitives with a node transform read in world space, stylized closed, written back whole") {
  TempDir dir;
  const tinygltf::Model original = split_sphere();
  save(original, dir.file("ball.gltf"), false);
  const MeshFile in = read_mesh(dir.file("ball.gltf"));
  REQUIRE(in.gltf);
  CHECK(in.F.rows() == icosphere(2).F.rows());
  CHECK(in.V.rows() > icosphere(2).V.rows());  // the cut's vertices twice
  // Vertex 0 of the first primitive, moved by the node: scale 2, 45 degrees about y, translation.
  const std::vector<unsigned char> p0 =
      accessor_bytes(original, original.meshes[0].primitives[0].attributes.at("POSITION"));
  float local[3];
  std::memcpy(local, p0.data(), sizeof local);
  const Eigen::Vector3d expected =
      Eigen::Vector3d(10, 0, -2) + 2.0 * (Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY()) *
                                          Eigen::Vector3d(local[0], local[1], local[2]));
  CHECK((in.V.row(0).transpose() - expected).norm() < 1e-6);

  std::filesystem::create_directory(dir.file("out"));
  const auto run = run_cubist("stylize '" + dir.file("ball.gltf") + "' -o '" + dir.file("out/cubic.gltf") +
                              "' --lambda 0.5");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("tangents") != std::string::npos);  // dropped, and said so
  const MeshFile out = read_mesh(dir.file("out/cubic.gltf"));
  REQUIRE(out.V.rows() == in.V.rows());
  const double diagonal = (in.V.colwise().maxCoeff() - in.V.colwise().minCoeff()).norm();
  CHECK((out.V - in.V).rowwise().norm().maxCoeff() > 1e-2 * diagonal);  // it did stylize
  const Weld weld = weld_vertices(in.V, in.F, weld_tolerance(in.V, in.F));
  CHECK(weld.merged > 0);
  for (Eigen::Index i = 0; i < in.V.rows(); ++i)  // the seam stays closed
    CHECK((out.V.row(i) - out.V.row(weld.first_copy[weld.of_input[i]])).norm() <= 1e-9 * diagonal);

  const tinygltf::Model written = load(dir.file("out/cubic.gltf"), false);
  CHECK(read_text(dir.file("out/cubic.gltf")).find("cubic.bin") != std::string::npos);
  REQUIRE(written.meshes.size() == 1);
  REQUIRE(written.meshes[0].primitives.size() == 2);
  for (int p = 0; p < 2; ++p) {
    const auto& before = original.meshes[0].primitives[p].attributes;
    const auto& after = written.meshes[0].primitives[p].attributes;
    CHECK(accessor_bytes(written, after.at("TEXCOORD_0")) ==
          accessor_bytes(original, before.at("TEXCOORD_0")));
    CHECK(after.count("TANGENT") == 0);
    CHECK(written.meshes[0].primitives[p].material == 0);
  }
  CHECK(written.nodes[0].translation == original.nodes[0].translation);
  CHECK(written.nodes[0].rotation == original.nodes[0].rotation);
  CHECK(written.nodes[0].scale == original.nodes[0].scale);
  CHECK(written.materials[0].name == "checker");
  CHECK(written.images[0].uri == "../textures/checker.png");  // still the same file, from out/

  // The same as a .glb: one binary buffer, the same mesh.
  REQUIRE(
      run_cubist("stylize '" + dir.file("ball.gltf") + "' -o '" + dir.file("cubic.glb") + "' -q --lambda 0.5")
          .exit_code == 0);
  const tinygltf::Model glb = load(dir.file("cubic.glb"), true);
  CHECK(glb.buffers.size() == 1);
  CHECK(glb.images[0].uri == "textures/checker.png");
  const MeshFile from_glb = read_mesh(dir.file("cubic.glb"));
  CHECK((from_glb.V - out.V).cwiseAbs().maxCoeff() < 1e-5 * diagonal);
}

TEST_CASE("glTF: --mesh stylizes one mesh by name and leaves the others as they were") {
  TempDir dir;
  tinygltf::Model two = split_sphere();
  two.meshes.push_back(two.meshes[0]);  // a copy with accessors and bytes of its own
  two.meshes[1].name = "other";
  for (tinygltf::Primitive& p : two.meshes[1].primitives)
    for (auto& [name, accessor] : p.attributes) {
      const std::vector<unsigned char> bytes = accessor_bytes(two, accessor);
      tinygltf::BufferView view;
      view.buffer = 0;
      view.byteOffset = two.buffers[0].data.size();
      view.byteLength = bytes.size();
      two.buffers[0].data.insert(two.buffers[0].data.end(), bytes.begin(), bytes.end());
      two.bufferViews.push_back(view);
      two.accessors.push_back(two.accessors[accessor]);
      two.accessors.back().bufferView = static_cast<int>(two.bufferViews.size()) - 1;
      two.accessors.back().byteOffset = 0;
      accessor = static_cast<int>(two.accessors.size()) - 1;
    }
  tinygltf::Node second;
  second.mesh = 1;
  two.nodes.push_back(second);
  two.scenes[0].nodes.push_back(1);
  save(two, dir.file("two.glb"), true);
  CHECK(read_mesh(dir.file("two.glb")).F.rows() == 2 * icosphere(2).F.rows());
  const MeshFile ball = read_mesh(dir.file("two.glb"), {.gltf_mesh = "ball"});
  CHECK(ball.F.rows() == icosphere(2).F.rows());
  REQUIRE(run_cubist("stylize '" + dir.file("two.glb") + "' -o '" + dir.file("out.glb") + "' --mesh other -q")
              .exit_code == 0);
  const tinygltf::Model out = load(dir.file("out.glb"), true);
  const auto &kept = two.meshes[0].primitives[0].attributes, changed = two.meshes[1].primitives[0].attributes;
  CHECK(accessor_bytes(out, kept.at("POSITION")) == accessor_bytes(two, kept.at("POSITION")));
  CHECK(out.meshes[0].primitives[0].attributes.count("TANGENT") == 1);  // not this mesh's to drop
  CHECK(accessor_bytes(out, changed.at("POSITION")) != accessor_bytes(two, changed.at("POSITION")));
  const auto wrong =
      run_cubist("stylize '" + dir.file("two.glb") + "' -o '" + dir.file("never.glb") + "' --mesh nope");
  CHECK(wrong.exit_code != 0);
  CHECK(wrong.output.find("no mesh is named 'nope' (the meshes: 'ball', 'other')") != std::string::npos);
}

TEST_CASE("glTF: a mesh of another format becomes a glTF of one mesh, and back") {
  TempDir dir;
  const TriangleMesh blob = sample_mesh("blob", 2);
  write_mesh(dir.file("blob.glb"), make_mesh_file(blob.V, blob.F), blob.V);
  const MeshFile m = read_mesh(dir.file("blob.glb"));
  CHECK(m.F == blob.F);
  CHECK((m.V - blob.V.cast<float>().cast<double>()).cwiseAbs().maxCoeff() == 0.0);
  const tinygltf::Model model = load(dir.file("blob.glb"), true);
  CHECK(model.meshes[0].primitives[0].attributes.count("NORMAL") == 1);
  write_mesh(dir.file("blob.obj"), m, m.V);
  CHECK(read_mesh(dir.file("blob.obj")).V == m.V);
  CHECK(lost_in_conversion(m, MeshFormat::obj).empty());
}

TEST_CASE("glTF: bad files are refused with one line naming the file, and nothing is written") {
  TempDir dir;
  auto refusal = [&](const tinygltf::Model& model, const std::string& name, bool binary) {
    save(model, dir.file(name), binary);
    const auto run = run_cubist("stylize '" + dir.file(name) + "' -o '" + dir.file("never.glb") + "'");
    CHECK(run.exit_code != 0);
    CHECK(!std::filesystem::exists(dir.file("never.glb")));
    CHECK(run.output.find(dir.file(name)) != std::string::npos);
    return run.output;
  };
  tinygltf::Model lines = split_sphere();
  lines.meshes[0].primitives[1].mode = TINYGLTF_MODE_LINE;
  CHECK(refusal(lines, "lines.gltf", false).find("mode 1 is not triangles") != std::string::npos);
  tinygltf::Model beyond = split_sphere();
  beyond.accessors[beyond.meshes[0].primitives[0].attributes.at("POSITION")].count += 1000;
  CHECK(refusal(beyond, "beyond.glb", true).find("reaches past the end of its buffer") != std::string::npos);
  tinygltf::Model wrong_index = split_sphere();
  wrong_index.meshes[0].primitives[0].indices = 99;
  CHECK(refusal(wrong_index, "index.gltf", false).find("accessor out of bounds") != std::string::npos);

  save(split_sphere(), dir.file("ball.gltf"), false);
  std::filesystem::remove(dir.file("ball.bin"));
  const auto missing =
      run_cubist("stylize '" + dir.file("ball.gltf") + "' -o '" + dir.file("never.glb") + "'");
  CHECK(missing.exit_code != 0);
  CHECK(missing.output.find("ball.bin") != std::string::npos);
  const std::string glb = [&] {
    save(split_sphere(), dir.file("whole.glb"), true);
    return read_text(dir.file("whole.glb"));
  }();
  write_text(dir.file("cut.glb"), glb.substr(0, glb.size() / 2));
  const auto cut = run_cubist("stylize '" + dir.file("cut.glb") + "' -o '" + dir.file("never.glb") + "'");
  CHECK(cut.exit_code != 0);
  CHECK(cut.output.find("cut.glb") != std::string::npos);
  CHECK(!std::filesystem::exists(dir.file("never.glb")));
}

namespace {

// A skinned sphere as exporters write one: positions in centimetres, an armature node that
// scales them to metres and moves them, two joints whose inverse bind matrices undo their own
// transforms below the armature, every vertex on the first joint, and the mesh's own node
// carrying a scale of 0.0254 that glTF says to ignore for a skinned mesh.
tinygltf::Model skinned_sphere(Eigen::Matrix4d& placement) {
  const TriangleMesh sphere = icosphere(3);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.buffers.emplace_back();
  std::vector<float> positions;
  std::vector<unsigned char> joints;
  std::vector<float> weights;
  for (Eigen::Index i = 0; i < sphere.V.rows(); ++i) {
    for (int c = 0; c < 3; ++c) positions.push_back(static_cast<float>(100.0 * sphere.V(i, c)));
    joints.insert(joints.end(), {0, 0, 0, 0});
    weights.insert(weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
  }
  const std::vector<uint32_t> indices(sphere.F.data(), sphere.F.data() + sphere.F.size());
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      add_accessor(model, positions, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, static_cast<int>(sphere.V.rows()));
  model.accessors.back().minValues = {-100, -100, -100};
  model.accessors.back().maxValues = {100, 100, 100};
  primitive.attributes["JOINTS_0"] = add_accessor(model, joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                                  TINYGLTF_TYPE_VEC4, static_cast<int>(sphere.V.rows()));
  primitive.attributes["WEIGHTS_0"] = add_accessor(model, weights, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                   TINYGLTF_TYPE_VEC4, static_cast<int>(sphere.V.rows()));
  primitive.indices = add_accessor(model, indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                   static_cast<int>(indices.size()));
  tinygltf::Mesh mesh;
  mesh.name = "fox";
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  // Nodes: 0 the armature (cm to m, moved), 1 and 2 the joints, 3 the skinned mesh.
  tinygltf::Node armature, root, tip, body;
  armature.scale = {0.01, 0.01, 0.01};
  armature.translation = {2.0, 0.5, -1.0};
  armature.children = {1};
  root.translation = {0.0, 10.0, 0.0};
  root.children = {2};
  tip.translation = {0.0, 50.0, 0.0};
  body.mesh = 0;
  body.skin = 0;
  body.scale = {0.0254, 0.0254, 0.0254};
  model.nodes = {armature, root, tip, body};
  // Inverse bind matrices: the inverse of each joint's transform below the armature (column-major).
  std::vector<float> inverse_bind;
  for (const double height : {10.0, 60.0}) {
    Eigen::Matrix4f ibm = Eigen::Matrix4f::Identity();
    ibm(1, 3) = static_cast<float>(-height);
    inverse_bind.insert(inverse_bind.end(), ibm.data(), ibm.data() + 16);
  }
  tinygltf::Skin skin;
  skin.joints = {1, 2};
  skin.skeleton = 0;
  skin.inverseBindMatrices =
      add_accessor(model, inverse_bind, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 2);
  model.skins.push_back(skin);
  model.scenes.push_back(tinygltf::Scene{});
  model.scenes[0].nodes = {0, 3};
  model.defaultScene = 0;
  placement = Eigen::Matrix4d::Identity();  // the armature's: joint 1 x its inverse bind matrix
  placement.topLeftCorner<3, 3>() *= 0.01;
  placement.col(3).head<3>() << 2.0, 0.5, -1.0;
  return model;
}

}  // namespace

TEST_CASE("glTF: a skinned mesh is placed by its joints, not its node, and written back with its skin") {
  TempDir dir;
  Eigen::Matrix4d placement;
  const tinygltf::Model model = skinned_sphere(placement);
  save(model, dir.file("fox.glb"), true);
  const MeshFile fox = read_mesh(dir.file("fox.glb"));
  const TriangleMesh sphere = icosphere(3);
  // Where the skeleton draws it: 2 m across at the armature's place, not 0.0254 of that.
  for (Eigen::Index i = 0; i < sphere.V.rows(); ++i) {
    const Eigen::Vector3d expected = (placement * (100.0 * sphere.V.row(i).transpose()).homogeneous()).head<3>();
    CHECK((fox.V.row(i).transpose() - expected).norm() < 1e-5);
  }
  const auto run = run_cubist("stylize '" + dir.file("fox.glb") + "' -o '" + dir.file("cubic.glb") + "' --lambda 0.5");
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  CHECK(run.output.find("collapsed") == std::string::npos);
  CHECK(run.output.find("iteration limit") == std::string::npos);
  const tinygltf::Model out = load(dir.file("cubic.glb"), true);
  // Joints, weights and inverse bind matrices as they were, byte for byte; the skin and nodes too.
  const auto bytes_of = [](const tinygltf::Model& m, int accessor) {
    const tinygltf::Accessor& a = m.accessors[accessor];
    const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
    const auto begin = m.buffers[v.buffer].data.begin() + static_cast<std::ptrdiff_t>(v.byteOffset + a.byteOffset);
    return std::vector<unsigned char>(begin, begin + static_cast<std::ptrdiff_t>(v.byteLength - a.byteOffset));
  };
  const tinygltf::Primitive& before = model.meshes[0].primitives[0];
  const tinygltf::Primitive& after = out.meshes[0].primitives[0];
  for (const char* attribute : {"JOINTS_0", "WEIGHTS_0"})
    CHECK(bytes_of(model, before.attributes.at(attribute)) == bytes_of(out, after.attributes.at(attribute)));
  CHECK(bytes_of(model, model.skins[0].inverseBindMatrices) == bytes_of(out, out.skins[0].inverseBindMatrices));
  CHECK(out.skins[0].joints == model.skins[0].joints);
  CHECK(out.nodes[3].skin == 0);
  CHECK(out.nodes[3].scale == model.nodes[3].scale);
  // Positions back in the mesh's own frame (centimetres): the result read again sits where the
  // stylized one was, in the skeleton's place.
  const MeshFile cubic = read_mesh(dir.file("cubic.glb"));
  const Eigen::RowVector3d rest_centre = fox.V.colwise().mean(), centre = cubic.V.colwise().mean();
  CHECK((centre - rest_centre).norm() < 0.05);
  const double extent = (cubic.V.colwise().maxCoeff() - cubic.V.colwise().minCoeff()).maxCoeff();
  CHECK(extent > 1.5);
  CHECK(extent < 2.5);
}
