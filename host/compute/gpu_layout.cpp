#include "gpu_layout.h"

#include <algorithm>
#include <cstddef>

namespace cubist::vk {

static_assert(sizeof(gpu::vec4) == 16);
static_assert(sizeof(gpu::EdgeTerm) == 32 && offsetof(gpu::EdgeTerm, a) == 16);
static_assert(sizeof(gpu::RotationTerm) == 32 && offsetof(gpu::RotationTerm, vertex) == 16);
static_assert(sizeof(gpu::AdmmState) == 80 && offsetof(gpu::AdmmState, basis0) == 32);
static_assert(sizeof(gpu::Partial) == 48 && offsetof(gpu::Partial, max_iterations) == 32);
static_assert(sizeof(gpu::LocalStepPush) == 80 && offsetof(gpu::LocalStepPush, vertex_count) == 16 &&
              offsetof(gpu::LocalStepPush, style_faces) == 40 &&
              offsetof(gpu::LocalStepPush, rho_max) == 56 && offsetof(gpu::LocalStepPush, rhs_base) == 72);

gpu::vec4 to_vec4(const Eigen::Vector3d& v, double w) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()),
          static_cast<float>(w)};
}

gpu::AdmmState to_gpu(const AdmmState& s, double scale) {
  return {to_vec4(s.z, s.rho), to_vec4(s.u, scale), to_vec4(s.basis.row(0).transpose()),
          to_vec4(s.basis.row(1).transpose()), to_vec4(s.basis.row(2).transpose())};
}

AdmmState from_gpu(const gpu::AdmmState& s) {
  AdmmState out;
  out.z = Eigen::Vector3d(s.z_rho.x, s.z_rho.y, s.z_rho.z);
  out.rho = s.z_rho.w;
  out.u = Eigen::Vector3d(s.u.x, s.u.y, s.u.z);
  const gpu::vec4* rows[3] = {&s.basis0, &s.basis1, &s.basis2};
  for (int r = 0; r < 3; ++r) out.basis.row(r) = Eigen::RowVector3d(rows[r]->x, rows[r]->y, rows[r]->z);
  return out;
}

std::vector<gpu::EdgeTerm> edge_terms(const SpokesAndRims& edges) {
  std::vector<gpu::EdgeTerm> out(edges.weight.size());
  for (int i = 0; i + 1 < static_cast<int>(edges.offsets.size()); ++i)
    for (int t = edges.offsets[i]; t < edges.offsets[i + 1]; ++t) {
      const EdgeTerm e = edges.term(i, t);
      const Eigen::Vector3d d = (edges.rest.row(e.b) - edges.rest.row(e.a)).transpose();
      out[t] = {to_vec4(d, e.weight), static_cast<uint32_t>(e.a), static_cast<uint32_t>(e.b), 0, 0};
    }
  return out;
}

std::vector<gpu::RotationTerm> rotation_terms(const RhsGather& rhs) {
  std::vector<gpu::RotationTerm> out(rhs.rest.size());
  for (size_t t = 0; t < out.size(); ++t)
    out[t] = {to_vec4(Eigen::Map<const Eigen::Vector3d>(rhs.rest[t].data())), static_cast<uint32_t>(rhs.rings->vertex[t]),
              0, 0, 0};
  return out;
}

std::vector<gpu::vec4> vertex_data(const LocalStepData& data) {
  std::vector<gpu::vec4> out(data.normals.rows());
  for (Eigen::Index i = 0; i < data.normals.rows(); ++i)
    out[i] = to_vec4(data.normals.row(i).transpose(), data.style_weight(i));
  return out;
}

namespace {
gpu::vec4 to_vec4(const StylePlane& plane) { return vk::to_vec4(plane.normal, plane.distance); }
}  // namespace

std::vector<gpu::vec4> style_rows(const PolyhedralStyle* style) {
  if (!style) return {gpu::vec4{}};
  std::vector<gpu::vec4> rows;
  for (const StylePlane& face : style->faces()) rows.push_back(to_vec4(face));
  for (const StylePlane& side : style->sides()) rows.push_back(to_vec4(side));
  for (const StyleEdge& edge : style->edges()) {
    rows.push_back(to_vec4(edge.start));
    rows.push_back(to_vec4(edge.direction, 1.0 / edge.direction.squaredNorm()));
  }
  for (const Eigen::Vector3d& v : style->vertices()) rows.push_back(to_vec4(v));
  return rows;
}

gpu::LocalStepPush admm_push(const AdmmParameters& admm, const StyleFrame& style, size_t vertex_count) {
  const PolyhedralStyle* polyhedron = style.polyhedron.get();
  auto count = [](size_t k) { return static_cast<uint32_t>(k); };
  gpu::LocalStepPush push{};
  push.axis_weights = to_vec4(style.weights);
  push.vertex_count = count(vertex_count);
  push.max_iterations = count(admm.max_iterations);
  push.eps_abs = static_cast<float>(admm.eps_abs);
  push.eps_rel = static_cast<float>(admm.eps_rel);
  push.mu = static_cast<float>(admm.mu);
  push.tau = static_cast<float>(admm.tau);
  push.style_faces = count(polyhedron ? polyhedron->faces().size() : 0);
  push.style_sides = count(polyhedron ? polyhedron->max_sides() : 0);
  push.style_edges = count(polyhedron ? polyhedron->edges().size() : 0);
  push.style_vertices = count(polyhedron ? polyhedron->vertices().size() : 0);
  // No bound (infinite rho_growth) becomes float's largest, which rho * tau never passes.
  push.rho_max = static_cast<float>(std::min(admm.rho_growth * admm.rho0, 3e38));
  return push;
}

}  // namespace cubist::vk
