#include "solver/step_backend.h"

#include <string>
#include <utility>

#include "cubist/error.h"
#include "solver/global_step.h"

namespace cubist {

namespace {
class CpuBackend final : public StepBackend {
public:
  // The per-vertex buffers come with the first run or warm start, not with the backend: a fine
  // level's backend is made while its coarse levels still run and hold their own.
  explicit CpuBackend(const StepInput& input) : data_(input.local), rhs_(input.rhs), admm_(input.admm) {}

  LocalStepSums run(const Vertices& U, Eigen::Ref<Vertices> b) override {
    allocate();
    const LocalStepSums sums = local_step(data_, U, admm_, buffers_);
    arap_rhs(rhs_, buffers_.rotations, b);
    return sums;
  }

  void reset_warm_start() override {
    buffers_.reset(data_, admm_);
    allocated_ = true;
  }
  void vertex_axes_changed() override { reset_warm_start(); }

  // data_ is the Stylizer's own, which already holds the new weights.
  void style_weight_changed() override {}  // local_step() reads it every run

  std::vector<AdmmState> warm_start() const override {
    return allocated_ ? buffers_.admm : initial_admm_states(data_, admm_);
  }
  const std::vector<AdmmState>* host_warm_start() const override {
    return allocated_ ? &buffers_.admm : nullptr;
  }
  void set_warm_start(std::vector<AdmmState> state) override {
    if (allocated_) {
      if (state.size() != buffers_.admm.size())
        throw InternalError("a warm start of " + std::to_string(state.size()) + " states for " +
                            std::to_string(buffers_.admm.size()) + " vertices");
      buffers_.admm = std::move(state);
      return;
    }
    buffers_.reset(data_, std::move(state));
    allocated_ = true;
  }

  std::vector<Eigen::Matrix3d> rotations() const override {
    if (allocated_) return buffers_.rotations;
    return std::vector<Eigen::Matrix3d>(data_.normals.rows(), Eigen::Matrix3d::Identity());
  }
  std::string name() const override { return "cpu"; }

private:
  const LocalStepData& data_;
  const RhsGather& rhs_;
  AdmmParameters admm_;
  LocalStepBuffers buffers_;
  bool allocated_ = false;
  void allocate() {
    if (!allocated_) reset_warm_start();
  }
};
}  // namespace

std::unique_ptr<StepBackend> make_cpu_backend(const StepInput& input) {
  return std::make_unique<CpuBackend>(input);
}

}  // namespace cubist
