#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "io/gltf_accessors.h"
#include "io/gltf_io.h"
#include "io/gltf_prepass.h"
#include "io/confined_path.h"
#include "io/text_reader.h"

namespace cubist {

namespace {

// Pixels are never needed: external images and images in buffer views are written back by
// reference, so only an image held in a data URI keeps its (still encoded) bytes.
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  if (image->uri.empty() && image->bufferView < 0) image->image.assign(bytes, bytes + size);
  return true;
}

// The files a glTF names are opened only when cubist's checks (gltf_prepass.h) listed them: a
// buffer whose URI stays inside the glTF's folder, still inside once symbolic links are followed,
// no larger than its byteLength, read as cubist reads every file (a regular file, never a FIFO).
// Images are never read (they are written back by reference), and the working folder, which
// tinygltf also searches, is never looked in.
struct BufferReads {
  const GltfBufferFiles& allowed;
  std::string refusal;  // the first read refused, as cubist words it (tinygltf's words wrap it)
  std::vector<std::string> read;
};
bool file_exists(const std::string& path, void* reads) {
  return static_cast<const BufferReads*>(reads)->allowed.max_bytes.count(path) > 0;
}
std::string path_as_given(const std::string& path, void*) { return path; }
bool read_named_file(std::vector<unsigned char>* out, std::string* error, const std::string& path, void* reads) {
  auto& context = *static_cast<BufferReads*>(reads);
  const auto allowed = context.allowed.max_bytes.find(path);
  try {
    if (allowed == context.allowed.max_bytes.end()) throw InputError(path + ": not a buffer of this file");
    check_regular_file(path);
    if (!resolves_inside(path, context.allowed.folder))
      throw InputError(path + ": leads outside the glTF's folder (through a symbolic link)");
    const std::string bytes = read_whole_file(path, allowed->second);
    if (bytes.empty()) throw InputError(path + ": the file is empty");  // tinygltf would read its byte 0
    out->assign(bytes.begin(), bytes.end());
    context.read.push_back(path);
    return true;
  } catch (const InputError& e) {
    if (context.refusal.empty()) context.refusal = e.what();
    if (error) *error += std::string(e.what()) + "\n";
    return false;
  }
}
bool never_write(std::string* error, const std::string&, const std::vector<unsigned char>&, void*) {
  if (error) *error += "cubist's glTF reader writes no files\n";
  return false;
}

Eigen::Matrix4d local_transform(const tinygltf::Node& node, int index, const GltfReader& reader) {
  const std::string name = "node " + std::to_string(index);
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int k = 0; k < 16; ++k) M(k % 4, k / 4) = node.matrix[k];  // column-major
    // glTF node transforms are affine: a projective last row means nothing to a mesh, and
    // writing back could not undo it.
    if (M.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
      reader.fail(name + " has a matrix that is not affine (its last row is not 0 0 0 1)");
    return M;
  }
  if (!node.matrix.empty())
    reader.fail(name + " has a matrix of " + std::to_string(node.matrix.size()) + " numbers, not 16");
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3)
    T.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4)
    T.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2])
                 .normalized());
  if (node.scale.size() == 3) T.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return T.matrix();
}

}  // namespace

double transform_condition(const Eigen::Matrix4d& M) {
  const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::Matrix3d>(M.topLeftCorner<3, 3>()).singularValues();
  return s(2) > 0 ? s(0) / s(2) : HUGE_VAL;
}

namespace {

// The world transform of every node: its ancestors' local transforms and its own, whether or
// not a scene shows it (a skin's joints need not be in one). A cycle in a broken file is refused.
std::vector<Eigen::Matrix4d> node_world_transforms(const tinygltf::Model& model, const GltfReader& reader) {
  const int n = static_cast<int>(model.nodes.size());
  std::vector<int> parent(static_cast<size_t>(n), -1);
  for (int i = 0; i < n; ++i)
    for (const int c : model.nodes[i].children) {
      if (c < 0 || c >= n) reader.fail("node " + std::to_string(i) + " has a child that does not exist");
      if (parent[c] >= 0 && parent[c] != i) reader.fail("node " + std::to_string(c) + " has two parents");
      parent[c] = i;
    }
  std::vector<Eigen::Matrix4d> world(static_cast<size_t>(n));
  std::vector<int> state(static_cast<size_t>(n), 0);  // 0 to do, 1 on the path being resolved, 2 done
  for (int start = 0; start < n; ++start) {
    std::vector<int> path;
    for (int v = start; v >= 0 && state[v] != 2; v = parent[v]) {
      if (state[v] == 1) reader.fail("the node hierarchy has a cycle through node " + std::to_string(v));
      state[v] = 1;
      path.push_back(v);
    }
    for (auto v = path.rbegin(); v != path.rend(); ++v) {
      const Eigen::Matrix4d local = local_transform(model.nodes[*v], *v, reader);
      world[*v] = parent[*v] >= 0 ? Eigen::Matrix4d(world[parent[*v]] * local) : local;
      state[*v] = 2;
    }
  }
  return world;
}

// Where a skin places its mesh: a skinned vertex is drawn at the sum over its joints of
// weight x (joint's world transform x its inverse bind matrix) x position. In the bind pose those
// products are one and the same transform for every joint; cubist stylizes the bind pose and
// takes that transform from the skin's first joint (in another pose, the first joint's rigid
// placement), so that the mesh sits among the others as the skeleton places it.
Eigen::Matrix4d skin_placement(const tinygltf::Model& model, int skin_index, const GltfReader& reader) {
  if (skin_index >= static_cast<int>(model.skins.size()))
    reader.fail("a node uses skin " + std::to_string(skin_index) + ", which does not exist");
  const tinygltf::Skin& skin = model.skins[skin_index];
  const std::string what = "skin " + std::to_string(skin_index);
  if (skin.joints.empty()) reader.fail(what + " has no joints");
  const int joint = skin.joints[0];
  if (joint < 0 || joint >= static_cast<int>(model.nodes.size()))
    reader.fail(what + " names joint node " + std::to_string(joint) + ", which does not exist");
  Eigen::Matrix4d inverse_bind = Eigen::Matrix4d::Identity();
  if (skin.inverseBindMatrices >= 0) {
    const auto e = reader.elements(skin.inverseBindMatrices, TINYGLTF_TYPE_MAT4, what + " inverseBindMatrices");
    if (e.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT || e.count < static_cast<int>(skin.joints.size()))
      reader.fail(what + ": inverseBindMatrices must be float, one per joint");
    for (int k = 0; k < 16; ++k) inverse_bind(k % 4, k / 4) = reader.component(e, 0, k);  // column-major
  }
  return node_world_transforms(model, reader)[static_cast<size_t>(joint)] * inverse_bind;
}

// The world transform of the first node that draws each mesh (identity for a mesh no node draws),
// walking the default scene (or every scene) depth first.
std::vector<Eigen::Matrix4d> mesh_transforms(const tinygltf::Model& model, const GltfReader& reader) {
  std::vector<Eigen::Matrix4d> world(model.meshes.size(), Eigen::Matrix4d::Identity());
  std::vector<bool> placed(model.meshes.size(), false), visited(model.nodes.size(), false);
  std::vector<int> roots;
  if (model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size()))
    roots = model.scenes[model.defaultScene].nodes;
  for (const tinygltf::Scene& scene : model.scenes)
    roots.insert(roots.end(), scene.nodes.begin(), scene.nodes.end());
  std::vector<std::pair<int, Eigen::Matrix4d>> stack;
  for (auto r = roots.rbegin(); r != roots.rend(); ++r) stack.emplace_back(*r, Eigen::Matrix4d::Identity());
  while (!stack.empty()) {
    const auto [index, parent] = stack.back();
    stack.pop_back();
    if (index < 0 || index >= static_cast<int>(model.nodes.size()))
      reader.fail("a scene names node " + std::to_string(index) + ", which does not exist");
    if (visited[index]) continue;  // a node in two scenes, or a cycle in a broken file
    visited[index] = true;
    const tinygltf::Node& node = model.nodes[index];
    const Eigen::Matrix4d M = parent * local_transform(node, index, reader);
    if (!M.allFinite()) reader.fail("node " + std::to_string(index) + " has a transform that is not finite");
    // Writing back undoes the transform: one that flattens space (or nearly) cannot be undone.
    if (node.mesh >= 0 && transform_condition(M) > 1e8)
      reader.fail("node " + std::to_string(index) + " has a transform that flattens its mesh (singular)");
    if (node.mesh >= static_cast<int>(model.meshes.size()))
      reader.fail("node " + std::to_string(index) + " draws a mesh that does not exist");
    if (node.mesh >= 0 && !placed[node.mesh]) {
      // A skinned mesh is placed by its skin's joints, never by its own node (glTF 2.0, 3.7.3).
      world[node.mesh] = node.skin >= 0 ? skin_placement(model, node.skin, reader) : M;
      if (transform_condition(world[node.mesh]) > 1e8 || !world[node.mesh].allFinite())
        reader.fail("node " + std::to_string(index) + "'s skin places its mesh with a transform that flattens it");
      placed[node.mesh] = true;
    }
    for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) stack.emplace_back(*c, M);
  }
  return world;
}

void read_colours_and_texcoords(const GltfReader& reader, const tinygltf::Primitive& primitive,
                                const GltfSpan& span, std::vector<Eigen::RowVector2d>& uv,
                                std::vector<Eigen::RowVector3d>& rgb, const std::string& what) {
  if (const auto t = primitive.attributes.find("TEXCOORD_0"); t != primitive.attributes.end()) {
    const auto e = reader.elements(t->second, TINYGLTF_TYPE_VEC2, what + " TEXCOORD_0");
    if (e.count == span.count)
      for (int i = 0; i < e.count; ++i)
        uv[span.first_vertex + i] << reader.component(e, i, 0), reader.component(e, i, 1);
  }
  if (const auto c = primitive.attributes.find("COLOR_0"); c != primitive.attributes.end()) {
    const auto& accessors = reader.model().accessors;
    const bool four = c->second >= 0 && c->second < static_cast<int>(accessors.size()) &&
                      accessors[c->second].type == TINYGLTF_TYPE_VEC4;
    const int type = four ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3;
    const auto e = reader.elements(c->second, type, what + " COLOR_0");
    if (e.count == span.count)
      for (int i = 0; i < e.count; ++i)
        for (int k = 0; k < 3; ++k) rgb[span.first_vertex + i](k) = reader.component(e, i, k);
  }
}

}  // namespace

namespace {

tinygltf::Model load_model(const std::string& path, bool binary, std::vector<std::string>& buffer_files) {
  const std::string bytes = read_whole_file(path);
  if (bytes.size() > std::numeric_limits<std::uint32_t>::max())  // the most tinygltf takes
    throw InputError(path + ": is larger than 4 GiB, the most a glTF's JSON or GLB may be");
  std::error_code error;
  const std::filesystem::path folder = std::filesystem::absolute(path, error).parent_path();
  if (error) throw InputError(path + ": cannot find its folder: " + error.message());
  GlbContainer glb;
  if (binary) {
    glb = check_glb_container(bytes, path);
  } else {
    glb.json = bytes;
  }
  const GltfBufferFiles allowed_buffers = check_gltf_json(glb.json, path, folder);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_encoded_image, nullptr);
  BufferReads reads{allowed_buffers, {}, {}};
  loader.SetFsCallbacks({file_exists, path_as_given, read_named_file, never_write, &reads});
  loader.SetStoreOriginalJSONForExtrasAndExtensions(false);
  std::string message, warning;
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromMemory(&model, &message, &warning,
                                              reinterpret_cast<const unsigned char*>(bytes.data()), glb.length,
                                              folder.string())
                : loader.LoadASCIIFromString(&model, &message, &warning, bytes.data(),
                                             static_cast<unsigned int>(bytes.size()), folder.string());
  } catch (const std::bad_alloc&) {
    throw InputError(path + ": out of memory while parsing it");
  } catch (const std::exception& e) {  // tinygltf indexes with at() where its checks fall short
    throw InputError(path + ": not a readable glTF (" + e.what() + ")");
  }
  if (!ok && !reads.refusal.empty()) throw InputError(path + ": a buffer: " + reads.refusal);
  if (!ok)
    throw InputError(path + ": " +
                     (message.empty() ? "not a readable glTF" : message.substr(0, message.find('\n'))));
  buffer_files = std::move(reads.read);
  return model;
}

void require_mesh_named(const tinygltf::Model& model, const std::string& only, const GltfReader& reader) {
  if (only.empty() || std::any_of(model.meshes.begin(), model.meshes.end(),
                                  [&](const tinygltf::Mesh& m) { return m.name == only; }))
    return;
  std::string names;
  for (const tinygltf::Mesh& m : model.meshes) names += (names.empty() ? "'" : ", '") + m.name + "'";
  reader.fail("no mesh is named '" + only + "' (the meshes: " + (names.empty() ? "none" : names) + ")");
}

// The world-space vertices and triangles of the primitives read so far, with TEXCOORD_0 and
// COLOR_0 where a primitive has them (NaN where not), for other formats.
struct Gathered {
  std::vector<Eigen::RowVector3d> positions;
  std::vector<int> triangles;
  std::vector<Eigen::RowVector2d> uv;
  std::vector<Eigen::RowVector3d> rgb;
  bool normals = false;
};

// Primitive p of mesh m: its positions once per POSITION accessor (primitives may share one),
// its triangles in the gathered numbering.
void read_primitive(const GltfReader& reader, int m, int p, const Eigen::Matrix4d& world, GltfData& data,
                    Gathered& out) {
  const tinygltf::Model& model = reader.model();
  const tinygltf::Primitive& primitive = model.meshes[m].primitives[p];
  const std::string what = "mesh " + std::to_string(m) +
                           (model.meshes[m].name.empty() ? "" : " '" + model.meshes[m].name + "'") +
                           " primitive " + std::to_string(p);
  if (primitive.mode != TINYGLTF_MODE_TRIANGLES && primitive.mode != -1)
    reader.fail(what + ": mode " + std::to_string(primitive.mode) +
                " is not triangles (points, lines and strips are not stylized)");
  const auto position = primitive.attributes.find("POSITION");
  if (position == primitive.attributes.end()) reader.fail(what + " has no POSITION");
  const auto e = reader.elements(position->second, TINYGLTF_TYPE_VEC3, what + " POSITION");
  if (e.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT) reader.fail(what + ": POSITION is not float");
  auto span = std::find_if(data.spans.begin(), data.spans.end(),
                           [&](const GltfSpan& s) { return s.accessor == position->second; });
  if (span == data.spans.end()) {
    GltfSpan s{position->second, static_cast<int>(out.positions.size()), e.count, world, {}};
    for (int i = 0; i < e.count; ++i) {
      const Eigen::Vector3d p3 = (s.world * reader.float3(e, i).homogeneous()).hnormalized();
      if (!p3.allFinite()) reader.fail(what + ": POSITION " + std::to_string(i) + " is not finite");
      out.positions.emplace_back(p3.transpose());
    }
    data.spans.push_back(s);
    span = data.spans.end() - 1;
    out.uv.resize(out.positions.size(), Eigen::RowVector2d::Constant(std::nan("")));
    out.rgb.resize(out.positions.size(), Eigen::RowVector3d::Constant(std::nan("")));
    read_colours_and_texcoords(reader, primitive, *span, out.uv, out.rgb, what);
  }
  if (const auto normal = primitive.attributes.find("NORMAL"); normal != primitive.attributes.end()) {
    out.normals = true;
    const auto n = reader.elements(normal->second, TINYGLTF_TYPE_VEC3, what + " NORMAL");
    if (n.component_type != TINYGLTF_COMPONENT_TYPE_FLOAT || n.count != e.count)
      reader.fail(what + ": NORMAL must be float, one per position");
    span->normal_accessors.push_back(normal->second);
  }
  data.tangents = data.tangents || primitive.attributes.count("TANGENT") > 0;
  const std::vector<int> corners = reader.indices(primitive, e.count, what);
  if (corners.size() % 3 != 0)
    reader.fail(what + ": " + std::to_string(corners.size()) + " indices are not whole triangles");
  for (const int c : corners) out.triangles.push_back(span->first_vertex + c);
}

void fill_mesh(const Gathered& in, MeshFile& mesh) {
  mesh.normals = in.normals;
  mesh.V.resize(static_cast<Eigen::Index>(in.positions.size()), 3);
  for (size_t i = 0; i < in.positions.size(); ++i) mesh.V.row(static_cast<Eigen::Index>(i)) = in.positions[i];
  const std::vector<int>& triangles = in.triangles;
  mesh.F.resize(static_cast<Eigen::Index>(triangles.size() / 3), 3);
  for (size_t t = 0; t < triangles.size() / 3; ++t)
    for (int c = 0; c < 3; ++c) mesh.F(static_cast<Eigen::Index>(t), c) = triangles[3 * t + c];
  const auto no_uv = [](const Eigen::RowVector2d& t) { return t.hasNaN(); };
  if (std::none_of(in.uv.begin(), in.uv.end(), no_uv)) {
    mesh.texcoords.resize(mesh.V.rows(), 2);
    for (size_t i = 0; i < in.uv.size(); ++i) mesh.texcoords.row(static_cast<Eigen::Index>(i)) = in.uv[i];
  } else {
    mesh.texcoords_at_seams = !std::all_of(in.uv.begin(), in.uv.end(), no_uv);  // on some primitives only
  }
  if (std::none_of(in.rgb.begin(), in.rgb.end(), [](const Eigen::RowVector3d& c) { return c.hasNaN(); })) {
    mesh.colours.resize(mesh.V.rows(), 3);
    for (size_t i = 0; i < in.rgb.size(); ++i) mesh.colours.row(static_cast<Eigen::Index>(i)) = in.rgb[i];
  }
  mesh.polygon_corners = triangles;
  mesh.polygon_offsets.resize(triangles.size() / 3 + 1);
  for (size_t t = 0; t < mesh.polygon_offsets.size(); ++t) mesh.polygon_offsets[t] = static_cast<int>(3 * t);
}

}  // namespace

void read_gltf(const std::string& path, MeshFile& mesh, const std::string& only) {
  auto data = std::make_shared<GltfData>();
  data->model = load_model(path, mesh.format == MeshFormat::glb, data->buffer_files);
  const tinygltf::Model& model = data->model;
  GltfReader reader(path, data->model);
  const std::vector<Eigen::Matrix4d> world = mesh_transforms(model, reader);
  require_mesh_named(model, only, reader);
  Gathered gathered;
  for (size_t m = 0; m < model.meshes.size(); ++m) {
    if (!only.empty() && model.meshes[m].name != only) continue;
    data->meshes.push_back(static_cast<int>(m));
    for (size_t p = 0; p < model.meshes[m].primitives.size(); ++p)
      read_primitive(reader, static_cast<int>(m), static_cast<int>(p), world[m], *data, gathered);
  }
  refuse_shared_bytes(*data, reader);
  if (gathered.triangles.empty())
    reader.fail(only.empty() ? "no triangles in any mesh" : "no triangles in mesh '" + only + "'");
  fill_mesh(gathered, mesh);
  mesh.gltf = std::move(data);
}

void lost_from_gltf(const GltfData& data, std::vector<std::string>& lost) {
  const tinygltf::Model& model = data.model;
  const bool moved = std::any_of(data.spans.begin(), data.spans.end(),
                                 [](const GltfSpan& s) { return !s.world.isIdentity(0.0); });
  if (!model.materials.empty()) lost.push_back("materials");
  if (!model.textures.empty()) lost.push_back("textures");
  if (moved) lost.push_back("node transforms (positions are written in world space)");
  if (model.nodes.size() > 1) lost.push_back("the node hierarchy");
  if (!model.skins.empty()) lost.push_back("skins");
  if (!model.animations.empty()) lost.push_back("animations");
}

}  // namespace cubist
