// The local step and the right-hand side on a Vulkan device (shaders/local_step.comp,
// shaders/rhs.comp), in float; the sparse solve stays on the CPU.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "cubist/backend.h"
#include "layout.h"
#include "solver/step_backend.h"
#include "vulkan_buffer.h"
#include "vulkan_context.h"
#include "vulkan_handle.h"
#include "vulkan_kernel.h"

namespace cubist::vk {

// Buffers are allocated once per mesh and the command buffer recorded once; each run() uploads
// the positions (4n floats), runs both kernels, waits on one fence and downloads the right-hand
// side (4n floats) and one small partial sum per workgroup.
class VulkanBackend final : public StepBackend {
public:
  VulkanBackend(const StepInput& input, std::shared_ptr<Context> context);
  ~VulkanBackend() override;

  LocalStepSums run(const Vertices& U, Eigen::Ref<Vertices> b) override;
  void style_weight_changed() override;
  void reset_warm_start() override;
  void vertex_axes_changed() override;
  std::vector<AdmmState> warm_start() const override;
  void set_warm_start(std::vector<AdmmState> state) override;
  std::vector<Eigen::Matrix3d> rotations() const override;
  std::string name() const override;
  bool shares_host_cores() const override { return context_->info().type == "CPU"; }

  // For tests: S_pre of every vertex from the last run, and the right-hand side for given
  // rotations (uploaded, then only rhs.comp runs).
  std::vector<Eigen::Matrix3d> covariances() const;
  // How many dispatches a local step takes: 1 unless the mesh exceeds a binding (layout.h).
  size_t dispatch_chunks() const { return chunks_.size(); }
  void rhs_for(const std::vector<Eigen::Matrix3d>& R, Vertices& b);

private:
  void create_buffers(const RhsGather& rhs);
  void create_timestamps();
  void record();
  std::vector<gpu::AdmmState> initial_state() const;
  std::vector<gpu::AdmmState> to_gpu(const std::vector<AdmmState>& state) const;
  std::vector<gpu::vec4> axis_rows() const;
  std::vector<Eigen::Matrix3d> read_matrices(const Buffer& rows) const;

  std::shared_ptr<Context> context_;
  const LocalStepData& data_;
  int n_;
  uint32_t groups_;
  uint32_t partial_count_;  // subgroups in all workgroups
  AdmmParameters admm_;
  Buffer edge_terms_, rhs_terms_, offsets_, vertex_data_, positions_, state_, rotations_, covariance_, rhs_,
      partials_, axes_, style_;
  Buffer positions_upload_, rhs_readback_, partials_readback_;
  // A run of vertices dispatched with its own windows of the large buffers (layout.h).
  struct Chunk {
    uint32_t first, end;           // vertices [first, end)
    uint32_t edge_base, edge_end;  // its window of edge terms
    uint32_t rhs_base, rhs_end;    // and of right-hand side terms
  };
  void plan_chunks(const std::vector<uint32_t>& offsets);
  void bind_chunks();
  gpu::LocalStepPush push_for(const Chunk& chunk) const;
  std::vector<Chunk> chunks_;
  std::vector<std::unique_ptr<BufferSet>> sets_;  // one per chunk
  uint32_t padded_n_ = 0;  // n rounded up to a whole workgroup: the stride of the rotation rows
  std::optional<Kernel> local_kernel_, rhs_kernel_;
  CommandBuffer commands_;
  Fence fence_;
  QueryPool timestamps_;       // none where the queue cannot take timestamps
  double timestamp_ms_ = 0.0;  // milliseconds per timestamp tick
};

// A factory for Stylizer: every Stylizer made with it runs on `context`'s device.
BackendFactory vulkan_backend(std::shared_ptr<Context> context);

}  // namespace cubist::vk
