// How the local step's large arrays are cut into dispatches when they exceed one binding
// (maxStorageBufferRange): chunks of whole workgroups, each with its own descriptor set.
#include <algorithm>

#include "layout.h"
#include "vulkan_backend.h"
#include "vulkan_error.h"

namespace cubist::vk {

// Chunks of whole workgroups, each as long as its windows fit one binding: the terms of its
// vertices (from an aligned start), their warm-start states, axes and covariances.
void VulkanBackend::plan_chunks(const std::vector<uint32_t>& offsets) {
  const unsigned long long limit = context_->info().max_storage_buffer_range;
  const unsigned long long alignment =
      std::max<unsigned long long>(context_->info().storage_offset_alignment, 1);
  const uint32_t n = static_cast<uint32_t>(n_), block = gpu::kWorkgroupSize;
  const uint32_t* edge = offsets.data();
  const uint32_t* rhs = offsets.data() + n + 1;
  // The largest term index <= first whose byte offset the device can bind at.
  auto aligned = [&](uint32_t first, size_t size) {
    while (first > 0 && (static_cast<unsigned long long>(first) * size) % alignment != 0) --first;
    return first;
  };
  auto fits = [&](uint32_t first, uint32_t end) {
    const uint32_t e0 = aligned(edge[first], sizeof(gpu::EdgeTerm)),
                   r0 = aligned(rhs[first], sizeof(gpu::RotationTerm));
    return (edge[end] - e0) * sizeof(gpu::EdgeTerm) <= limit &&
           (rhs[end] - r0) * sizeof(gpu::RotationTerm) <= limit &&
           (end - first) * sizeof(gpu::AdmmState) <= limit && (end - first) * 3 * sizeof(gpu::vec4) <= limit;
  };
  chunks_.clear();
  for (uint32_t first = 0; first < n;) {
    uint32_t end = std::min(n, first + block);
    if (!fits(first, end))
      throw VulkanUnavailable("the mesh is too large for " + context_->info().name + ": the terms of " +
                              std::to_string(block) + " vertices do not fit one binding of " +
                              std::to_string(limit) + " bytes");
    while (end < n && fits(first, std::min(n, end + block))) end = std::min(n, end + block);
    chunks_.push_back({first, end, aligned(edge[first], sizeof(gpu::EdgeTerm)), edge[end],
                       aligned(rhs[first], sizeof(gpu::RotationTerm)), rhs[end]});
    first = end;
  }
}

void VulkanBackend::bind_chunks() {
  sets_.clear();
  const VkDeviceSize rows = sizeof(gpu::vec4) * static_cast<VkDeviceSize>(padded_n_);
  for (const Chunk& chunk : chunks_) {
    auto set = std::make_unique<BufferSet>(*context_, gpu::kBindingCount);
    const VkDeviceSize count = chunk.end - chunk.first;
    // A window of no terms still needs a range: one term (there is always one in the buffer).
    auto window = [](uint32_t base, uint32_t end) { return VkDeviceSize{std::max(end, base + 1) - base}; };
    set->bind(gpu::kBindingEdgeTerms, edge_terms_, sizeof(gpu::EdgeTerm) * VkDeviceSize{chunk.edge_base},
              sizeof(gpu::EdgeTerm) * window(chunk.edge_base, chunk.edge_end));
    set->bind(gpu::kBindingRhsTerms, rhs_terms_, sizeof(gpu::RotationTerm) * VkDeviceSize{chunk.rhs_base},
              sizeof(gpu::RotationTerm) * window(chunk.rhs_base, chunk.rhs_end));
    set->bind(gpu::kBindingOffsets, offsets_);
    set->bind(gpu::kBindingVertexData, vertex_data_);
    set->bind(gpu::kBindingPositions, positions_);
    set->bind(gpu::kBindingState, state_, sizeof(gpu::AdmmState) * VkDeviceSize{chunk.first},
              sizeof(gpu::AdmmState) * count);
    set->bind(gpu::kBindingRotations, rotations_, 0, rows);
    set->bind(gpu::kBindingRotations1, rotations_, rows, rows);
    set->bind(gpu::kBindingRotations2, rotations_, 2 * rows, rows);
    set->bind(gpu::kBindingCovariance, covariance_, 3 * sizeof(gpu::vec4) * VkDeviceSize{chunk.first},
              3 * sizeof(gpu::vec4) * count);
    set->bind(gpu::kBindingRhs, rhs_);
    set->bind(gpu::kBindingPartials, partials_);
    set->bind(gpu::kBindingAxes, axes_, 3 * sizeof(gpu::vec4) * VkDeviceSize{chunk.first},
              3 * sizeof(gpu::vec4) * count);
    set->bind(gpu::kBindingStyle, style_);
    sets_.push_back(std::move(set));
  }
}
}  // namespace cubist::vk
