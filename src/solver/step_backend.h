// The per-vertex half of an iteration, behind an interface so that it can run on the CPU (here)
// or on a GPU (host/, through Vulkan) while the sparse solve stays on the CPU.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "solver/admm.h"
#include "cubist/backend.h"
#include "cubist/mesh.h"
#include "solver/local_step.h"
#include "geometry/spokes_and_rims.h"

namespace cubist {

// What the rest mesh fixes, as the Stylizer precomputed it. The backend reads it through these
// references for as long as it lives (the data is too large to copy: the edge terms alone are
// 12 per vertex): it outlives the backend, and when the Stylizer changes local.style_weight or
// local.vertex_axes it says so with style_weight_changed() or vertex_axes_changed().
struct StepInput {
  const LocalStepData& local;
  const RhsGather& rhs;
  const AdmmParameters& admm;
};

class StepBackend {
public:
  virtual ~StepBackend() = default;
  // Fits every vertex's rotation at positions U (normalised frame), warm-started, and writes the
  // spokes-and-rims right-hand side b for those rotations.
  virtual LocalStepSums run(const Vertices& U, Eigen::Ref<Vertices> b) = 0;
  // Back to the deterministic start z = n, u = 0, rho = rho0 (to study the warm start's worth).
  virtual void reset_warm_start() = 0;
  // input.local.vertex_axes changed: the split variable's frame changed, so the warm start
  // restarts.
  virtual void vertex_axes_changed() = 0;
  // input.local.style_weight changed (lambda did): the warm start is kept.
  virtual void style_weight_changed() = 0;
  // The warm start as it is now, one state per vertex, and a replacement for it (as when a
  // coarser level's solution is carried to this mesh). Taken by value, so that a caller that
  // moves it in leaves one copy resident, not two (at a million vertices each is 128 MB).
  virtual std::vector<AdmmState> warm_start() const = 0;
  virtual void set_warm_start(std::vector<AdmmState> state) = 0;
  // The warm start where the backend holds it in host memory already (no copy: at a million
  // vertices it is 128 MB), else null.
  virtual const std::vector<AdmmState>* host_warm_start() const { return nullptr; }
  // The rotations of the last run.
  virtual std::vector<Eigen::Matrix3d> rotations() const = 0;
  // "cpu", or the device's name.
  virtual std::string name() const = 0;
  // True when the backend's device computes on the host's own cores (lavapipe): then the rest
  // of the iteration should leave them alone rather than keep OpenMP threads spinning.
  virtual bool shares_host_cores() const { return false; }
};

// The reference: local_step() and arap_rhs() in double precision.
std::unique_ptr<StepBackend> make_cpu_backend(const StepInput& input);

}  // namespace cubist
