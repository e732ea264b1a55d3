// The solver's data in the structures of shaders/layout.h: what the local-step kernel and its
// test kernel read, packed the same way for both.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "solver/admm.h"
#include "solver/local_step.h"
#include "layout.h"
#include "geometry/polyhedral_style.h"

namespace cubist::vk {

gpu::vec4 to_vec4(const Eigen::Vector3d& v, double w = 0.0);

// One warm start in layout.h's form; `scale` is the vertex's factor on eps_abs and rho_max.
gpu::AdmmState to_gpu(const AdmmState& state, double scale);
AdmmState from_gpu(const gpu::AdmmState& state);

// Each term's rest edge d with its weight, and its two vertices.
std::vector<gpu::EdgeTerm> edge_terms(const SpokesAndRims& edges);
std::vector<gpu::RotationTerm> rotation_terms(const RhsGather& rhs);
// Per vertex: the rest normal and lambda_i a_i.
std::vector<gpu::vec4> vertex_data(const LocalStepData& data);

// The style polyhedron in the order LocalStepPush describes; one unused vec4 for the cube, since
// a binding needs a buffer.
std::vector<gpu::vec4> style_rows(const PolyhedralStyle* style);

// The ADMM constants and the style's counts of a local-step dispatch over `vertex_count`
// vertices; the chunk's fields (vertex_first, vertex_end, edge_base, rhs_base) are left zero.
gpu::LocalStepPush admm_push(const AdmmParameters& admm, const StyleFrame& style, size_t vertex_count);

}  // namespace cubist::vk
