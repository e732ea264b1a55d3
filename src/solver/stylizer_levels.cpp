// The coarse-to-fine part of the StylizerEngine: the simplified level below this one, the controls it
// is given, and the solution taken from it.
#include <algorithm>
#include <utility>

#include "util/free_memory.h"
#include "solver/stylizer_engine.h"
#include "util/timer.h"

namespace cubist {

namespace {
int coarse_levels_for(int vertices, int requested) {
  // Each level has about an eighth of the vertices of the one above, and none goes below
  // min_vertices, where a level's iterations cost little and a coarser one would not keep the
  // shape's features.
  constexpr int ratio = 8, min_vertices = 500, automatic_coarsest = 2000;
  int levels = 0;
  for (double n = vertices / double(ratio); n >= min_vertices; n /= ratio) {
    if (requested == StylizeOptions::automatic_levels ? n < automatic_coarsest : levels >= requested) break;
    ++levels;
  }
  return levels;
}

// The most faces at one vertex for which the mesh is simplified into coarse levels. The
// simplifier's work per collapse grows with the valence at it: a fan of 200k triangles around
// one vertex (a disk's centre, a 1M-corner polygon, an edge shared by 100k faces) took it 7 s to
// 3 minutes. Such meshes are solved on their own level only.
constexpr int kMaxCoarseningValence = 1024;

int max_valence(int vertex_count, const Faces& F) {
  std::vector<int> faces_at(static_cast<size_t>(vertex_count), 0);
  int most = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) most = std::max(most, ++faces_at[static_cast<size_t>(F(f, k))]);
  return most;
}

}  // namespace

void StylizerEngine::build_coarse_levels(const BackendFactory& backend) {
  const int levels = coarse_levels_for(static_cast<int>(V_.rows()), options_.coarse_levels);
  if (levels == 0 || max_valence(static_cast<int>(V_.rows()), F_) > kMaxCoarseningValence) return;
  const auto start = Clock::now();
  coarse_link_ = coarsen(V_, F_, static_cast<int>(V_.rows()) / 8);
  StylizeOptions coarse_options = options_;
  coarse_options.coarse_levels = levels - 1;
  coarse_ = std::unique_ptr<StylizerEngine>(
      new StylizerEngine(coarse_link_.mesh.V, coarse_link_.mesh.F, coarse_options, backend, depth_ + 1));
  setup_s_ += seconds_since(start) - coarse_->setup_s_;
}

// The coarse level is freed as soon as what the fine one needs of it is taken (its rotations
// carried over, its ADMM state), before the fine level's own buffers are made: at 643k vertices
// the two would otherwise be resident together.
void StylizerEngine::take_coarse_solution() {
  const auto start = Clock::now();
  std::vector<LevelSummary> coarse_levels = coarse_->levels();
  const std::vector<Eigen::Matrix3d> coarse_rotations = coarse_->rotations();
  const std::vector<AdmmState> coarse_state = coarse_->backend_->warm_start();
  std::vector<double> coarse_scale(coarse_state.size());
  for (size_t c = 0; c < coarse_scale.size(); ++c)
    coarse_scale[c] = coarse_->data_.admm_scale_of(static_cast<int>(c));
  elapsed_s_ = coarse_->elapsed_s_;
  coarse_.reset();
  // Now, not once the solve below has waited for the factorisation: that runs on a thread of its
  // own, whose allocations come from another heap and cannot reuse what the coarse level left.
  // And before the rotations are carried over, whose smoothing needs two per-vertex arrays of
  // matrices (144 MB at a million vertices).
  return_free_memory();
  std::vector<Eigen::Matrix3d> R = prolong_rotations(coarse_link_, {rhs_.rings->offsets, rhs_.rings->vertex}, coarse_rotations);
  U_ = V_;
  {
    Vertices b(V_.rows(), 3);
    arap_rhs(rhs_, R, b);
    solver().solve(b, U_, V_);  // waits for the factorisation where it still runs
  }
  return_free_memory();        // the factorisation's, and what the first solve left
  // ADMM starts at the carried rotations, with the coarse vertex's penalty and scaled dual u: every
  // term of a vertex's problem scales with its area, rho among them, while u = y / rho does not.
  std::vector<AdmmState> state(V_.rows());
  for (int v = 0; v < static_cast<int>(V_.rows()); ++v) {
    const Eigen::Vector3d z = data_.axes(v).transpose() * (R[v] * data_.normals.row(v).transpose());
    state[v] = initial_admm_state(z, options_.admm, data_.admm_scale_of(v));
    const int c = coarse_link_.seed[v];
    if (c < 0) continue;
    state[v].u = coarse_state[c].u;
    state[v].rho = coarse_state[c].rho * data_.admm_scale_of(v) / coarse_scale[c];
  }
  R = std::vector<Eigen::Matrix3d>();
  backend_->set_warm_start(std::move(state));
  const double seconds = seconds_since(start);
  coarse_levels.back().seconds += seconds;
  elapsed_s_ += seconds;
  finished_levels_ = std::move(coarse_levels);
}

std::vector<LevelSummary> StylizerEngine::levels() const {
  std::vector<LevelSummary> all = coarse_ ? coarse_->levels() : finished_levels_;
  all.push_back({depth_, static_cast<int>(V_.rows()), level_iterations_, setup_s_ + solver_build_s_,
                 level_seconds_, stop_reason()});
  return all;
}

}  // namespace cubist
