// Set-up leaves much of its memory free but kept by the C library: the factorisation's
// temporaries and a finished coarse level are freed in pieces of a few megabytes, which glibc
// keeps in its heaps for reuse instead of returning them (only blocks past its mmap threshold,
// which it raises up to 32 MiB as blocks are freed, go back at once). On rockerArm subdivided to
// 643k vertices that was some 200 MB of the iterations' resident memory.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

#include <Eigen/SparseCore>

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace cubist {

// Frees a sparse matrix's storage now. Assigning an empty matrix does not: Eigen 3.4 copies it in
// (it has no move assignment) and keeps the old capacity, so at a million vertices L and L_ff,
// 84 MB each, stayed allocated through the factorisation, whose peak they were meant to leave.
template <class Scalar>
void release(Eigen::SparseMatrix<Scalar>& matrix) {
  Eigen::SparseMatrix<Scalar>().swap(matrix);
}

// Returns the free memory of every heap to the system (pages inside a heap too, not only at its
// end). Milliseconds at most; called once a set-up or a level is done, never per iteration.
inline void return_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

// Memory for a large array that lives long and is read whole, often (the factor of the global
// step: 206 MB at 643k vertices, streamed twice per solve). Asked for in 2 MiB pages where the
// kernel gives them on request (transparent huge pages in `madvise` mode, Debian's default):
// 512 times fewer page faults when it is first written (zero-filling it in 4 KiB pages took
// 0.6 s at 643k vertices) and fewer TLB misses each time it is streamed. Not initialised.
class LargeBuffer {
public:
  LargeBuffer() = default;
  explicit LargeBuffer(std::size_t bytes) {
    if (bytes == 0) return;
    constexpr std::size_t huge_page = std::size_t{2} << 20;
    const std::size_t alignment = bytes >= huge_page ? huge_page : 64;
    const std::size_t rounded = (bytes + alignment - 1) / alignment * alignment;
    block_.reset(std::aligned_alloc(alignment, rounded));
    if (!block_) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (alignment == huge_page) madvise(block_.get(), rounded, MADV_HUGEPAGE);  // a hint only
#endif
  }
  void* data() const { return block_.get(); }

private:
  struct Free {
    void operator()(void* p) const { std::free(p); }
  };
  std::unique_ptr<void, Free> block_;
};

}  // namespace cubist
