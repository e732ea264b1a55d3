#include "solver/local_step.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <utility>

#include "cubist/error.h"
#include "geometry/vertex_geometry.h"
#include "util/lanes.h"
#include "util/svd3.h"

namespace cubist {

LocalStepData local_step_data(const Vertices& V, const Faces& F, const Eigen::SparseMatrix<double>& L,
                              double lambda) {
  LocalStepData data;
  data.edges = spokes_and_rims(V, F, L);
  data.normals = area_weighted_vertex_normals(V, F);
  data.style_weight = lambda * barycentric_areas(V, F);
  return data;
}

double style_energy(const LocalStepData& data, int i, const Eigen::Matrix3d& R) {
  const Eigen::Vector3d n = data.normals.row(i).transpose();
  const Vec3<double> y = transpose_times(from_eigen(data.axes(i)), from_eigen(R) * from_eigen(n));
  return style_term_of(broadcast_axes<double>(data.style), data.style_weight(i), y);
}

std::vector<AdmmState> initial_admm_states(const LocalStepData& data, const AdmmParameters& p) {
  std::vector<AdmmState> states(data.normals.rows());
  // z = A^T n: the split variable lives in the cube's frame.
  for (int i = 0; i < static_cast<int>(states.size()); ++i)
    states[i] = initial_admm_state(data.axes(i).transpose() * data.normals.row(i).transpose(), p,
                                   data.admm_scale_of(i));
  return states;
}

void LocalStepBuffers::reset(const LocalStepData& data, const AdmmParameters& p) {
  reset(data, initial_admm_states(data, p));
}

void LocalStepBuffers::reset(const LocalStepData& data, std::vector<AdmmState> warm_start) {
  const Eigen::Index n = data.normals.rows();
  if (static_cast<Eigen::Index>(warm_start.size()) != n)
    throw InternalError("a warm start of " + std::to_string(warm_start.size()) + " states for " +
                        std::to_string(n) + " vertices");
  rotations.assign(n, Eigen::Matrix3d::Identity());
  admm = std::move(warm_start);
  arap = style_term = Eigen::VectorXd::Zero(n);
  admm_statistics.assign(static_cast<std::size_t>((n + local_step_block - 1) / local_step_block), {});
}

namespace {
// S by columns, each column's three rows side by side in the lanes of `Column`: Lanes2 for rows
// (0, 1) and another for row 2 where the code is compiled for SSE2 (`split`), one Lanes4 where it
// is compiled for AVX2. A column's update is then one or two multiplies and adds instead of three
// scalar ones, and each element still sums w d_r e_c in term order (the same bits either way).
// `ends(t)` gives term t's two vertices.
template <class Column, class Ends>
[[gnu::always_inline]] inline VertexCovariance gather_terms(const SpokesAndRims& edges, int first, int last,
                                                            const Vertices& U, Ends&& ends) {
  constexpr bool split = width_of<Column> == 2;
  Column top[3] = {}, bottom[3] = {};  // bottom: row 2, where a column is split
  double squares = 0.0;
  const double* u = U.data();
  const double* v = edges.rest.data();
  for (int t = first; t < last; ++t) {
    const auto [a, b] = ends(t);
    const double weight = edges.weight[t];
    const double *ua = u + 3 * a, *ub = u + 3 * b;
    const double *va = v + 3 * a, *vb = v + 3 * b;
    const double e[3] = {ub[0] - ua[0], ub[1] - ua[1], ub[2] - ua[2]};
    const double d[3] = {vb[0] - va[0], vb[1] - va[1], vb[2] - va[2]};
    if constexpr (split) {
      const Column wd01 = weight * Column{d[0], d[1]}, wd2 = Column{weight * d[2], 0.0};
      for (int c = 0; c < 3; ++c) {
        top[c] += wd01 * e[c];
        bottom[c] += wd2 * e[c];
      }
    } else {
      const Column wd = weight * Column{d[0], d[1], d[2], 0.0};
      for (int c = 0; c < 3; ++c) top[c] += wd * e[c];
    }
    squares += weight * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  }
  Eigen::Matrix3d S;
  for (int c = 0; c < 3; ++c) {
    if constexpr (split)
      S.col(c) << top[c][0], top[c][1], bottom[c][0];
    else
      S.col(c) << top[c][0], top[c][1], top[c][2];
  }
  return {S, 0.5 * squares};
}

template <class Column>
[[gnu::always_inline]] inline VertexCovariance gather_vertex(const SpokesAndRims& edges, int i,
                                                             const Vertices& U) {
  const int first = edges.offsets[i], last = edges.offsets[i + 1];
  if (edges.is_wide(i)) {
    const std::array<int, 2>* ends = edges.wide_ends_of(i);
    return gather_terms<Column>(edges, first, last, U, [ends, first](int t) {
      return std::pair<int, int>(ends[t - first][0], ends[t - first][1]);
    });
  }
  const int* ring = edges.rings->of(i);
  const std::array<std::uint8_t, 2>* ends = edges.ends.data();
  return gather_terms<Column>(edges, first, last, U, [ring, ends](int t) {
    return std::pair<int, int>(ring[ends[t][0]], ring[ends[t][1]]);
  });
}

// A chunk's covariances at once, so that the processor's widest form is chosen once a chunk.
void gather_chunk_sse2(const SpokesAndRims& edges, int first, int last, const Vertices& U,
                       VertexCovariance* out) {
  for (int i = first; i < last; ++i) out[i - first] = gather_vertex<Lanes2>(edges, i, U);
}
__attribute__((target("avx2"))) void gather_chunk_avx2(const SpokesAndRims& edges, int first, int last,
                                                      const Vertices& U, VertexCovariance* out) {
  for (int i = first; i < last; ++i) out[i - first] = gather_vertex<Lanes4>(edges, i, U);
}

using GatherKernel = void (*)(const SpokesAndRims&, int, int, const Vertices&, VertexCovariance*);
GatherKernel gather_kernel(LaneWidth lanes) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2 && lanes != LaneWidth::two ? gather_chunk_avx2 : gather_chunk_sse2;
}
}  // namespace

VertexCovariance gather_covariance(const SpokesAndRims& edges, int i, const Vertices& U, LaneWidth lanes) {
  VertexCovariance covariance;
  gather_kernel(lanes)(edges, i, i + 1, U, &covariance);
  return covariance;
}

double arap_vertex_energy(const VertexCovariance& covariance, const Eigen::Matrix3d& R) {
  // tr(R S) = sum over terms of w e . (R d).
  const double rotated = (R.array() * covariance.S.transpose().array()).sum();
  return covariance.half_squares - rotated;
}

namespace {

constexpr int chunk_size = local_step_block;

void add(AdmmStatistics& sum, const AdmmStatistics& a) {
  sum.iterations += a.iterations;
  sum.most = std::max(sum.most, a.most);
  sum.capped += a.capped;
  sum.primal += a.primal;
  sum.dual += a.dual;
  sum.primal_max = std::max(sum.primal_max, a.primal_max);
  sum.dual_max = std::max(sum.dual_max, a.dual_max);
}

struct Chunk {
  const LocalStepData& data;
  const AdmmParameters& p;
  int first, last;
  // Per vertex first .. last - 1, at [i - first]: S_pre, the ADMM start in and its last iterate
  // out, and the results.
  const VertexCovariance* covariance;
  AdmmState* state;
  Eigen::Matrix3d* rotation;
  int* iterations;
  bool* capped;
  double *primal, *dual;
  double *arap, *style_term;  // the energy's terms at the rotation
  bool absolute;  // p's eps_abs and rho_max as they are, not scaled per vertex (the evaluator)
};

// ADMM for the chunk's vertices, `width` at a time, one per lane of L. A lane whose vertex stops
// (converged or at the iteration cap) stores its results and takes the chunk's next vertex, so a
// few slow vertices do not hold idle lanes: where most vertices stop after one iteration and a
// few run tens, that is most of the work. The results include the energy's two terms at the
// rotation, the style term from the A^T R n that the last iteration formed (a second pass over
// the vertices for them was 5% of an iteration). A lane's arithmetic depends on its own vertex
// only, so every vertex's result is the same bit for bit as the one-vertex kernel's, in whatever
// lane and order it runs. A lane with no vertex left solves S = 0, n = 0 and is never committed.
template <class L>
[[gnu::always_inline]] inline void fit_chunk(const Chunk& chunk) {
  constexpr int width = width_of<L>;
  const LocalStepData& data = chunk.data;
  Mat3<L> S_pre{};
  Vec3<L> normal{};
  L style_weight{}, eps_abs{}, rho_max{};
  AdmmVariables<L> state{};
  StyleFrameOf<L> style = broadcast_axes<L>(data.style);
  const StyleFrameOf<double> scalar_style = broadcast_axes<double>(data.style);
  const L zero = constant<L>(0.0);
  AdmmResult<L> result{identity3<L>(), zero, zero, zero, zero < zero, {}};
  int vertex[width];
  int next = chunk.first;
  auto load = [&](int k) {
    const int i = next < chunk.last ? next++ : -1;
    vertex[k] = i;
    const AdmmState st = i >= 0 ? chunk.state[i - chunk.first] : AdmmState{{0, 0, 0}, {0, 0, 0}, 1.0};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        S_pre.e[r][c][k] = i >= 0 ? chunk.covariance[i - chunk.first].S(r, c) : 0.0;
        state.basis.e[r][c][k] = st.basis(r, c);
        result.R.e[r][c][k] = r == c ? 1.0 : 0.0;
      }
      normal.e[r][k] = i >= 0 ? data.normals(i, r) : 0.0;
      state.z.e[r][k] = st.z(r);
      state.u.e[r][k] = st.u(r);
    }
    state.rho[k] = st.rho;
    style_weight[k] = i >= 0 ? data.style_weight(i) : 0.0;
    const double scale = i >= 0 && !chunk.absolute ? data.admm_scale_of(i) : 1.0;
    eps_abs[k] = chunk.p.eps_abs * scale;
    rho_max[k] = chunk.p.rho_growth * chunk.p.rho0 * scale;
    result.iterations[k] = result.primal[k] = result.dual[k] = 0.0;
    for (int r = 0; r < 3; ++r) result.frame_normal.e[r][k] = 0.0;
    if (i >= 0 && !data.vertex_axes.empty())  // each lane its own vertex's axes
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) style.axes.e[r][c][k] = data.vertex_axes[i](r, c);
  };
  auto store = [&](int k, bool converged) {
    const int i = vertex[k] - chunk.first;
    AdmmState& st = chunk.state[i];
    Eigen::Matrix3d& R = chunk.rotation[i];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        R(r, c) = result.R.e[r][c][k];
        st.basis(r, c) = state.basis.e[r][c][k];
      }
      st.z(r) = state.z.e[r][k];
      st.u(r) = state.u.e[r][k];
    }
    st.rho = state.rho[k];
    chunk.arap[i] = arap_vertex_energy(chunk.covariance[i], R);
    const Vec3<L>& frame_normal = result.frame_normal;
    const Vec3<double> y{{frame_normal.e[0][k], frame_normal.e[1][k], frame_normal.e[2][k]}};
    chunk.style_term[i] = style_term_of(scalar_style, style_weight[k], y);
    chunk.iterations[i] = static_cast<int>(result.iterations[k]);
    chunk.capped[i] = !converged;
    chunk.primal[i] = result.primal[k];
    chunk.dual[i] = result.dual[k];
  };
  for (int k = 0; k < width; ++k) load(k);
  const double cap = chunk.p.max_iterations;
  for (;;) {
    MaskOf<L> active = zero < zero;
    bool any_vertex = false;
    for (int k = 0; k < width; ++k) {
      active[k] = vertex[k] >= 0 ? -1 : 0;
      any_vertex |= vertex[k] >= 0;
    }
    if (!any_vertex) break;
    const MaskOf<L> stop =
        admm_iteration(S_pre, normal, style_weight, state, result, active, chunk.p, eps_abs, rho_max, style);
    for (int k = 0; k < width; ++k)
      if (vertex[k] >= 0 && (stop[k] != 0 || result.iterations[k] >= cap)) {
        store(k, stop[k] != 0);
        load(k);
      }
  }
}

// The same kernel compiled three times: for SSE2, which every x86-64 has; for AVX2, whose 16
// 256-bit registers hold four vertices' matrices; and for AVX-512, whose 32 512-bit ones hold
// eight. Only what is inlined here gets the wider instructions, so the rest of the program runs
// anywhere; nothing here calls out, which would cost AVX-SSE switches. With -ffp-contract=off
// (cmake/core.cmake) none fuses a multiply and an add, so all three give the same bits.
void fit_chunk_sse2(const Chunk& chunk) { fit_chunk<Lanes2>(chunk); }
__attribute__((target("avx2"))) void fit_chunk_avx2(const Chunk& chunk) { fit_chunk<Lanes4>(chunk); }
__attribute__((target("avx512f"))) void fit_chunk_avx512(const Chunk& chunk) { fit_chunk<Lanes8>(chunk); }

using ChunkKernel = void (*)(const Chunk&);
ChunkKernel kernel_for(LaneWidth lanes) {
  static const bool avx2 = __builtin_cpu_supports("avx2"), avx512 = __builtin_cpu_supports("avx512f");
  if (lanes == LaneWidth::two || !avx2) return fit_chunk_sse2;
  if (lanes == LaneWidth::four || !avx512) return fit_chunk_avx2;
  return fit_chunk_avx512;
}

}  // namespace

LocalStepSums local_step(const LocalStepData& data, const Vertices& U, const AdmmParameters& p,
                         LocalStepBuffers& buffers, LaneWidth lanes) {
  const int n = static_cast<int>(data.normals.rows());
  const ChunkKernel kernel = kernel_for(lanes);
  const GatherKernel gather = gather_kernel(lanes);
  // Fixed chunks: each lane computes exactly what the one-vertex kernel would, so neither the
  // lane width nor the thread count changes a bit of the result.
  const int chunks = (n + chunk_size - 1) / chunk_size;
#pragma omp parallel for schedule(dynamic, 2)
  for (int c = 0; c < chunks; ++c) {
    const int first = c * chunk_size, last = std::min(n, first + chunk_size);
    VertexCovariance covariance[chunk_size];
    int iterations[chunk_size];
    bool capped[chunk_size];
    double primal[chunk_size], dual[chunk_size];
    gather(data.edges, first, last, U, covariance);
    const Chunk chunk{data,       p,         first,  last,   covariance, buffers.admm.data() + first,
                      buffers.rotations.data() + first,      iterations, capped, primal, dual,
                      buffers.arap.data() + first, buffers.style_term.data() + first, false};
    kernel(chunk);
    AdmmStatistics& s = buffers.admm_statistics[static_cast<std::size_t>(c)];
    s = {};
    for (int k = 0; k < last - first; ++k)  // in vertex order, whatever order the lanes finished in
      add(s, {iterations[k], iterations[k], capped[k] ? 1 : 0, primal[k], dual[k], primal[k], dual[k]});
  }
  return summarise(buffers);
}

void evaluation_fit(const LocalStepData& data, const Vertices& U, const AdmmParameters& p,
                    const std::vector<AdmmState>& start, Eigen::VectorXd& arap, Eigen::VectorXd& style_term) {
  const int n = static_cast<int>(data.normals.rows());
  arap.resize(n);
  style_term.resize(n);
  const ChunkKernel kernel = kernel_for(LaneWidth::automatic);
  const int chunks = (n + chunk_size - 1) / chunk_size;
#pragma omp parallel for schedule(dynamic, 2)
  for (int c = 0; c < chunks; ++c) {
    const int first = c * chunk_size, last = std::min(n, first + chunk_size);
    VertexCovariance covariance[chunk_size];
    AdmmState state[chunk_size];
    Eigen::Matrix3d rotation[chunk_size];
    int iterations[chunk_size];
    bool capped[chunk_size];
    double primal[chunk_size], dual[chunk_size];
    for (int i = first; i < last; ++i) {
      covariance[i - first] = gather_covariance(data.edges, i, U);
      if (!start.empty()) {
        state[i - first] = start[i];
        continue;
      }
      // From the pure-ARAP rotation: z = A^T R0 n.
      Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d R0 = svd3::closest_rotation(covariance[i - first].S, basis);
      state[i - first] = {data.axes(i).transpose() * (R0 * data.normals.row(i).transpose()),
                          Eigen::Vector3d::Zero(), p.rho0, basis};
    }
    const Chunk chunk{data,   p,    first, last, covariance, state, rotation, iterations, capped, primal,
                      dual,   arap.data() + first, style_term.data() + first, true};
    kernel(chunk);
  }
}

LocalStepSums summarise(const LocalStepBuffers& buffers) {
  // In fixed blocks on every thread, the blocks' sums then added in block order: the same bits
  // on any thread count, and no pass over the vertices left serial. At most 256 blocks, so the
  // partial sums live on the stack. A block takes the energy's terms of its vertices and the
  // ADMM statistics of the 64-vertex tasks that start in it.
  struct Partial {
    double arap = 0.0, style_term = 0.0;
    AdmmStatistics admm;
  };
  constexpr Eigen::Index most_blocks = 256;
  const Eigen::Index n = buffers.arap.size();
  const Eigen::Index block = std::max<Eigen::Index>(8192, (n + most_blocks - 1) / most_blocks);
  const Eigen::Index blocks = (n + block - 1) / block;
  std::array<Partial, most_blocks> partial{};
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (Eigen::Index k = 0; k < blocks; ++k) {
    Partial& p = partial[static_cast<std::size_t>(k)];
    const Eigen::Index first = k * block, last = std::min(n, (k + 1) * block);
    for (Eigen::Index i = first; i < last; ++i) {
      p.arap += buffers.arap(i);
      p.style_term += buffers.style_term(i);
    }
    for (Eigen::Index c = (first + local_step_block - 1) / local_step_block; c * local_step_block < last; ++c)
      add(p.admm, buffers.admm_statistics[static_cast<std::size_t>(c)]);
  }
  LocalStepSums s;
  AdmmStatistics admm;
  for (Eigen::Index k = 0; k < blocks; ++k) {
    const Partial& p = partial[static_cast<std::size_t>(k)];
    s.arap += p.arap;
    s.style_term += p.style_term;
    add(admm, p.admm);
  }
  if (n == 0) return s;
  s.admm_max = admm.most;
  s.admm_capped = admm.capped;
  s.primal_max = admm.primal_max;
  s.dual_max = admm.dual_max;
  s.admm_mean = static_cast<double>(admm.iterations) / static_cast<double>(n);
  s.primal_mean = admm.primal / static_cast<double>(n);
  s.dual_mean = admm.dual / static_cast<double>(n);
  return s;
}

}  // namespace cubist
