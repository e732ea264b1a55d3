// The local step: one rotation per vertex by ADMM, all vertices independent.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "solver/admm.h"
#include "cubist/mesh.h"
#include "geometry/spokes_and_rims.h"

namespace cubist {

// What the rest mesh fixes for the local step.
struct LocalStepData {
  SpokesAndRims edges;
  Vertices normals;              // #V unit rest normals n_i (zero where undefined)
  Eigen::VectorXd style_weight;  // #V lambda_i a_i
  StyleFrame style;              // the style: polyhedron, axes, (cube) per-axis weights
  // Local orientations: per-vertex cube axes that replace style.axes (empty: none).
  std::vector<Eigen::Matrix3d> vertex_axes;
  // Per vertex, the factor on ADMM's rho0 and eps_abs (empty: 1 everywhere, the authors' absolute
  // constants). The Stylizer sets the vertex's area here, so that each vertex's ADMM solves its
  // problem, whose terms all scale with that area, to the same relative accuracy.
  Eigen::VectorXd admm_scale;
  const Eigen::Matrix3d& axes(int i) const { return vertex_axes.empty() ? style.axes : vertex_axes[i]; }
  double admm_scale_of(int i) const { return admm_scale.size() == 0 ? 1.0 : admm_scale(i); }
};

// lambda_i a_i |W (A^T R n)|_1 for one vertex, or lambda_i a_i h_P(A^T R n) for a polyhedral style.
double style_energy(const LocalStepData& data, int i, const Eigen::Matrix3d& R);

// The local step's data for rest mesh (V, F) with cotangent Laplacian L and one cubeness for
// all vertices.
LocalStepData local_step_data(const Vertices& V, const Faces& F, const Eigen::SparseMatrix<double>& L,
                              double lambda);

// Every vertex's deterministic ADMM start (z = A^T n, u = 0, rho0 times its scale).
std::vector<AdmmState> initial_admm_states(const LocalStepData& data, const AdmmParameters& p);

// What a block of vertices' ADMM did in one local step, summed in vertex order.
struct AdmmStatistics {
  long iterations = 0;
  int most = 0, capped = 0;  // the most iterations; how many vertices hit the cap
  double primal = 0.0, dual = 0.0, primal_max = 0.0, dual_max = 0.0;  // last residuals
};

// Per-vertex results of one local step. Allocated once; a step overwrites them.
struct LocalStepBuffers {
  std::vector<Eigen::Matrix3d> rotations;  // R_i
  std::vector<AdmmState> admm;             // warm-start state z, u, rho
  Eigen::VectorXd arap, style_term;        // per-vertex energy terms at the current U and R
  // Per block of local_step_block vertices, not per vertex: the step reports only their sums
  // (per vertex they were 21 MB at a million vertices).
  std::vector<AdmmStatistics> admm_statistics;

  void reset(const LocalStepData& data, const AdmmParameters& p);  // deterministic start
  // The same buffers with `admm` as the warm start (one state per vertex), without making the
  // deterministic one first.
  void reset(const LocalStepData& data, std::vector<AdmmState> warm_start);
};

// S_pre_i = sum over E_i of w d e^T at positions U, and with it the rest of what ARAP_i needs.
struct VertexCovariance {
  Eigen::Matrix3d S;
  double half_squares;  // 1/2 sum over E_i of w (|d|^2 + |e|^2)
};

// ARAP_i = 1/2 sum over E_i of w |R d - e|^2 = half_squares - tr(R S_pre), so that the edges are
// read once a step, not twice. The expansion loses the digits of the vertex's own scale,
// sum w |d|^2, where the vertex is nearly rigid: some 1e-16 of it, in double (a total energy
// off by 1e-16 of the mesh's; the float GPU kernel, which would lose 1e-7, sums term by term).
// The one formula of the CPU local step and the energy evaluator. (With the paper's cotangent
// weights, which can be negative, so can ARAP_i.)
double arap_vertex_energy(const VertexCovariance& covariance, const Eigen::Matrix3d& R);

// How many vertices the kernel fits side by side: eight where the processor has AVX-512F, four
// where it has AVX2, else two. The results are the same bit for bit; `two` and `four` are there
// to test that (`two` takes the SSE2 covariance gather too).
enum class LaneWidth { automatic, two, four };

// Vertex i's S_pre and squares at positions U. `lanes`: two takes the SSE2 form of the gather,
// any other width the AVX2 one where the processor has it (the same bits).
VertexCovariance gather_covariance(const SpokesAndRims& edges, int i, const Vertices& U,
                                   LaneWidth lanes = LaneWidth::automatic);

// Vertices a task of the local step fits: a multiple of every lane width.
constexpr int local_step_block = 64;

// Fits every rotation at positions U, warm-started from and updating `buffers.admm`.
LocalStepSums local_step(const LocalStepData& data, const Vertices& U, const AdmmParameters& p,
                         LocalStepBuffers& buffers, LaneWidth lanes = LaneWidth::automatic);

// The energy evaluation's fit: every vertex's ADMM at positions U with p's constants as they are
// (not scaled per vertex), from start[i] where given, else from the rotation closest to S_pre,
// by the local step's kernel; each vertex's ARAP and style terms at its rotation. The same bits
// as the one-vertex fit_rotation_admm would give.
void evaluation_fit(const LocalStepData& data, const Vertices& U, const AdmmParameters& p,
                    const std::vector<AdmmState>& start, Eigen::VectorXd& arap, Eigen::VectorXd& style_term);

// The sums of the last step, in vertex order so that they do not depend on the thread count.
LocalStepSums summarise(const LocalStepBuffers& buffers);

}  // namespace cubist
