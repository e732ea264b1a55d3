#include "vulkan_backend.h"

#include <algorithm>
#include <chrono>
#include <cstddef>

#include "gpu_layout.h"
#include "layout.h"
#include "local_step.spv.h"
#include "rhs.spv.h"
#include "util/timer.h"
#include "vulkan_error.h"

namespace cubist::vk {

namespace {

// A storage buffer larger than the device's maxStorageBufferRange cannot be bound.
void check_fits(const Context& context, const char* what, size_t bytes) {
  if (bytes > context.info().max_storage_buffer_range)
    throw VulkanUnavailable(std::string("the mesh is too large for ") + context.info().name + ": " + what +
                            " need " + std::to_string(bytes >> 20) + " MiB, the device binds " +
                            std::to_string(context.info().max_storage_buffer_range >> 20) + " MiB at most");
}

template <class T>
Buffer device_buffer(const Context& context, const std::vector<T>& contents) {
  Buffer buffer(context, contents.size() * sizeof(T), MemoryUse::device);
  write_buffer(context, buffer, contents.data(), contents.size() * sizeof(T));
  return buffer;
}

// Makes writes of `src_stage` visible to accesses of `dst_stage`.
void memory_barrier(VkCommandBuffer commands, VkPipelineStageFlags src_stage, VkAccessFlags src,
                    VkPipelineStageFlags dst_stage, VkAccessFlags dst) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = src;
  barrier.dstAccessMask = dst;
  vkCmdPipelineBarrier(commands, src_stage, dst_stage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}
}  // namespace

VulkanBackend::VulkanBackend(const StepInput& input, std::shared_ptr<Context> context)
    : context_(std::move(context)),
      data_(input.local),
      n_(static_cast<int>(input.local.normals.rows())),
      groups_(static_cast<uint32_t>((n_ + gpu::kWorkgroupSize - 1) / gpu::kWorkgroupSize)),
      partial_count_(groups_ * ((gpu::kWorkgroupSize + context_->info().subgroup_size - 1) /
                                context_->info().subgroup_size)),
      admm_(input.admm) {
  create_buffers(input.rhs);
  bind_chunks();
  local_kernel_.emplace(*context_, std::span<const uint32_t>(local_step_spirv), *sets_.front(),
                        static_cast<uint32_t>(sizeof(gpu::LocalStepPush)));
  rhs_kernel_.emplace(*context_, std::span<const uint32_t>(rhs_spirv), *sets_.front(),
                      static_cast<uint32_t>(sizeof(gpu::LocalStepPush)));
  create_timestamps();
  VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  fence_ = make_owned<Fence>(context_->device(), [&](VkFence* made) {
    VK_CHECK(vkCreateFence(context_->device(), &fence, nullptr, made));
  });
  commands_ = allocate_command_buffer(*context_);
  record();
}

void VulkanBackend::create_buffers(const RhsGather& rhs) {
  const Context& c = *context_;
  std::vector<uint32_t> offsets;
  offsets.reserve(2 * n_ + 2);
  for (int o : data_.edges.offsets) offsets.push_back(static_cast<uint32_t>(o));
  for (int o : rhs.rings->offsets) offsets.push_back(static_cast<uint32_t>(o));
  // What every dispatch binds whole must fit one binding; the rest is split (plan_chunks).
  padded_n_ = groups_ * gpu::kWorkgroupSize;
  check_fits(c, "the positions", sizeof(gpu::vec4) * padded_n_);
  check_fits(c, "the offsets", sizeof(uint32_t) * offsets.size());
  plan_chunks(offsets);
  edge_terms_ = device_buffer(c, edge_terms(data_.edges));
  rhs_terms_ = device_buffer(c, rotation_terms(rhs));
  offsets_ = device_buffer(c, offsets);
  vertex_data_ = device_buffer(c, vertex_data(data_));
  state_ = device_buffer(c, initial_state());
  const VkDeviceSize vec4s = sizeof(gpu::vec4) * static_cast<VkDeviceSize>(n_);
  positions_ = Buffer(c, vec4s, MemoryUse::device);
  rotations_ = Buffer(c, 3 * sizeof(gpu::vec4) * static_cast<VkDeviceSize>(padded_n_), MemoryUse::device);
  covariance_ = Buffer(c, 3 * vec4s, MemoryUse::device);
  rhs_ = Buffer(c, vec4s, MemoryUse::device);
  // Zeroed once: a subgroup slot that no subgroup writes (none, when subgroups are full) adds 0.
  partials_ = device_buffer(c, std::vector<gpu::Partial>(partial_count_, gpu::Partial{}));
  positions_upload_ = Buffer(c, vec4s, MemoryUse::upload);
  rhs_readback_ = Buffer(c, vec4s, MemoryUse::readback);
  partials_readback_ = Buffer(c, sizeof(gpu::Partial) * partial_count_, MemoryUse::readback);
  axes_ = device_buffer(c, axis_rows());
  style_ = device_buffer(c, style_rows(data_.style.polyhedron.get()));
}

// Where the queue can take timestamps: the kernels' own time, apart from the host's.
void VulkanBackend::create_timestamps() {
  VkPhysicalDeviceProperties properties;
  vkGetPhysicalDeviceProperties(context_->physical_device(), &properties);
  timestamp_ms_ = properties.limits.timestampPeriod * 1e-6;
  if (!properties.limits.timestampComputeAndGraphics) return;
  VkQueryPoolCreateInfo pool{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  pool.queryType = VK_QUERY_TYPE_TIMESTAMP;
  pool.queryCount = 4;
  timestamps_ = make_owned<QueryPool>(context_->device(), [&](VkQueryPool* made) {
    VK_CHECK(vkCreateQueryPool(context_->device(), &pool, nullptr, made));
  });
}

// The deterministic start z = A^T n, u = 0, rho = rho0 (times the vertex's scale), V = I.
std::vector<gpu::AdmmState> VulkanBackend::initial_state() const {
  return to_gpu(initial_admm_states(data_, admm_));
}

std::vector<gpu::AdmmState> VulkanBackend::to_gpu(const std::vector<AdmmState>& state) const {
  std::vector<gpu::AdmmState> out(state.size());
  for (size_t i = 0; i < state.size(); ++i)
    out[i] = vk::to_gpu(state[i], data_.admm_scale_of(static_cast<int>(i)));
  return out;
}

std::vector<AdmmState> VulkanBackend::warm_start() const {
  std::vector<gpu::AdmmState> state(n_);
  read_buffer(*context_, state_, state.data(), state.size() * sizeof(gpu::AdmmState));
  std::vector<AdmmState> out(n_);
  for (int i = 0; i < n_; ++i) out[i] = from_gpu(state[i]);
  return out;
}

void VulkanBackend::set_warm_start(std::vector<AdmmState> state) {
  const std::vector<gpu::AdmmState> gpu_state = to_gpu(state);
  write_buffer(*context_, state_, gpu_state.data(), gpu_state.size() * sizeof(gpu::AdmmState));
}

gpu::LocalStepPush VulkanBackend::push_for(const Chunk& chunk) const {
  gpu::LocalStepPush push = admm_push(admm_, data_.style, static_cast<size_t>(n_));
  push.vertex_first = chunk.first;
  push.vertex_end = chunk.end;
  push.edge_base = chunk.edge_base;
  push.rhs_base = chunk.rhs_base;
  return push;
}

// Rows of every vertex's cube axes.
std::vector<gpu::vec4> VulkanBackend::axis_rows() const {
  std::vector<gpu::vec4> rows(3 * static_cast<size_t>(n_));
  for (int i = 0; i < n_; ++i)
    for (int r = 0; r < 3; ++r) rows[3 * i + r] = to_vec4(data_.axes(i).row(r).transpose());
  return rows;
}

void VulkanBackend::vertex_axes_changed() {
  const std::vector<gpu::vec4> rows = axis_rows();
  write_buffer(*context_, axes_, rows.data(), rows.size() * sizeof(gpu::vec4));
  reset_warm_start();
}

void VulkanBackend::reset_warm_start() {
  const std::vector<gpu::AdmmState> state = initial_state();
  write_buffer(*context_, state_, state.data(), state.size() * sizeof(gpu::AdmmState));
}

// The members free themselves (also when the constructor throws part way), once the device is idle.
VulkanBackend::~VulkanBackend() { vkDeviceWaitIdle(context_->device()); }

// Recorded once, submitted every iteration.
void VulkanBackend::record() {
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  VK_CHECK(vkBeginCommandBuffer(commands_.get(), &begin));
  const VkDeviceSize vec4s = sizeof(gpu::vec4) * static_cast<VkDeviceSize>(n_);
  if (timestamps_) {
    vkCmdResetQueryPool(commands_.get(), timestamps_.get(), 0, 4);
    vkCmdWriteTimestamp(commands_.get(), VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, timestamps_.get(), 0);
  }
  // The previous submission is done with everything this one touches: its kernels read the
  // positions and wrote the warm start, its copies read b and the partial sums.
  memory_barrier(commands_.get(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                 VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  const VkBufferCopy positions{0, 0, vec4s};
  vkCmdCopyBuffer(commands_.get(), positions_upload_.handle(), positions_.handle(), 1, &positions);
  if (timestamps_) vkCmdWriteTimestamp(commands_.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, timestamps_.get(), 1);
  // The new positions are in place before the local step reads them.
  memory_barrier(commands_.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  // Chunks write disjoint vertices: no barrier between them.
  for (size_t k = 0; k < chunks_.size(); ++k) {
    const gpu::LocalStepPush push = push_for(chunks_[k]);
    local_kernel_->record(
        commands_.get(), *sets_[k], &push,
        (push.vertex_end - push.vertex_first + gpu::kWorkgroupSize - 1) / gpu::kWorkgroupSize);
  }
  // Every rotation is written before the right-hand side gathers its neighbours'.
  memory_barrier(commands_.get(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  for (size_t k = 0; k < chunks_.size(); ++k) {
    const gpu::LocalStepPush push = push_for(chunks_[k]);
    rhs_kernel_->record(
        commands_.get(), *sets_[k], &push,
        (push.vertex_end - push.vertex_first + gpu::kWorkgroupSize - 1) / gpu::kWorkgroupSize);
  }
  // b and the partial sums are complete before they are copied out.
  memory_barrier(commands_.get(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  if (timestamps_)
    vkCmdWriteTimestamp(commands_.get(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, timestamps_.get(), 2);
  const VkBufferCopy rhs{0, 0, vec4s};
  vkCmdCopyBuffer(commands_.get(), rhs_.handle(), rhs_readback_.handle(), 1, &rhs);
  const VkBufferCopy partials{0, 0, sizeof(gpu::Partial) * partial_count_};
  vkCmdCopyBuffer(commands_.get(), partials_.handle(), partials_readback_.handle(), 1, &partials);
  // The copies' results are visible to the host once the fence signals.
  memory_barrier(commands_.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  if (timestamps_) vkCmdWriteTimestamp(commands_.get(), VK_PIPELINE_STAGE_TRANSFER_BIT, timestamps_.get(), 3);
  VK_CHECK(vkEndCommandBuffer(commands_.get()));
}

LocalStepSums VulkanBackend::run(const Vertices& U, Eigen::Ref<Vertices> b) {
  LocalStepSums sums;
  auto start = Clock::now();
  auto* up = static_cast<gpu::vec4*>(positions_upload_.mapped());
  for (int i = 0; i < n_; ++i) up[i] = to_vec4(U.row(i).transpose());
  double host_ms = milliseconds_since(start);

  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = commands_.address();
  VK_CHECK(vkQueueSubmit(context_->queue(), 1, &submit, fence_.get()));
  VK_CHECK(vkWaitForFences(context_->device(), 1, fence_.address(), VK_TRUE, UINT64_MAX));
  VK_CHECK(vkResetFences(context_->device(), 1, fence_.address()));

  start = Clock::now();
  const auto* down = static_cast<const gpu::vec4*>(rhs_readback_.mapped());
  for (int i = 0; i < n_; ++i) b.row(i) << down[i].x, down[i].y, down[i].z;
  const auto* partial = static_cast<const gpu::Partial*>(partials_readback_.mapped());
  double iterations = 0.0;
  for (uint32_t g = 0; g < partial_count_; ++g) {  // in a fixed order: the same sum every time
    sums.arap += partial[g].sums.x;
    sums.style_term += partial[g].sums.y;
    iterations += partial[g].sums.z;
    sums.admm_capped += static_cast<int>(partial[g].sums.w);
    sums.admm_max = std::max(sums.admm_max, static_cast<int>(partial[g].max_iterations));
    sums.primal_mean += partial[g].residuals.x;
    sums.dual_mean += partial[g].residuals.y;
    sums.primal_max = std::max(sums.primal_max, static_cast<double>(partial[g].residuals.z));
    sums.dual_max = std::max(sums.dual_max, static_cast<double>(partial[g].residuals.w));
  }
  sums.admm_mean = n_ > 0 ? iterations / n_ : 0.0;
  sums.primal_mean /= std::max(n_, 1);
  sums.dual_mean /= std::max(n_, 1);
  host_ms += milliseconds_since(start);

  sums.transfer_ms = host_ms;
  if (timestamps_) {
    uint64_t ticks[4];
    if (vkGetQueryPoolResults(context_->device(), timestamps_.get(), 0, 4, sizeof ticks, ticks,
                              sizeof(uint64_t), VK_QUERY_RESULT_64_BIT) == VK_SUCCESS)
      sums.transfer_ms += static_cast<double>((ticks[1] - ticks[0]) + (ticks[3] - ticks[2])) * timestamp_ms_;
  }
  return sums;
}

void VulkanBackend::style_weight_changed() {
  const std::vector<gpu::vec4> contents = vertex_data(data_);
  write_buffer(*context_, vertex_data_, contents.data(), contents.size() * sizeof(gpu::vec4));
}

std::vector<Eigen::Matrix3d> VulkanBackend::read_matrices(const Buffer& rows) const {
  std::vector<gpu::vec4> values(3 * static_cast<size_t>(n_));
  read_buffer(*context_, rows, values.data(), values.size() * sizeof(gpu::vec4));
  std::vector<Eigen::Matrix3d> out(n_);
  for (int i = 0; i < n_; ++i)
    for (int r = 0; r < 3; ++r) {
      const gpu::vec4& v = values[3 * i + r];
      out[i].row(r) << v.x, v.y, v.z;
    }
  return out;
}

std::vector<Eigen::Matrix3d> VulkanBackend::rotations() const {
  std::vector<gpu::vec4> rows(3 * static_cast<size_t>(padded_n_));
  read_buffer(*context_, rotations_, rows.data(), rows.size() * sizeof(gpu::vec4));
  std::vector<Eigen::Matrix3d> out(n_);
  for (int i = 0; i < n_; ++i)
    for (int r = 0; r < 3; ++r) {
      const gpu::vec4& v = rows[static_cast<size_t>(r) * padded_n_ + i];
      out[i].row(r) << v.x, v.y, v.z;
    }
  return out;
}
std::vector<Eigen::Matrix3d> VulkanBackend::covariances() const { return read_matrices(covariance_); }

void VulkanBackend::rhs_for(const std::vector<Eigen::Matrix3d>& R, Vertices& b) {
  std::vector<gpu::vec4> rows(3 * static_cast<size_t>(padded_n_), gpu::vec4{});
  for (int i = 0; i < n_; ++i)
    for (int r = 0; r < 3; ++r)
      rows[static_cast<size_t>(r) * padded_n_ + i] = to_vec4(R[i].row(r).transpose());
  write_buffer(*context_, rotations_, rows.data(), rows.size() * sizeof(gpu::vec4));
  run_once(*context_, [&](VkCommandBuffer commands) {
    for (size_t k = 0; k < chunks_.size(); ++k) {
      const gpu::LocalStepPush push = push_for(chunks_[k]);
      rhs_kernel_->record(
          commands, *sets_[k], &push,
          (push.vertex_end - push.vertex_first + gpu::kWorkgroupSize - 1) / gpu::kWorkgroupSize);
    }
  });
  std::vector<gpu::vec4> values(n_);
  read_buffer(*context_, rhs_, values.data(), values.size() * sizeof(gpu::vec4));
  for (int i = 0; i < n_; ++i) b.row(i) << values[i].x, values[i].y, values[i].z;
}

std::string VulkanBackend::name() const { return "vulkan: " + context_->info().name; }

BackendFactory vulkan_backend(std::shared_ptr<Context> context) {
  return [context](const StepInput& input) -> std::unique_ptr<StepBackend> {
    return std::make_unique<VulkanBackend>(input, context);
  };
}

}  // namespace cubist::vk
