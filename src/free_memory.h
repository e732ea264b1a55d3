// Set-up leaves much of its memory free but kept by the C library: the factorisation's
// temporaries and a finished coarse level are freed in pieces of a few megabytes, which glibc
// keeps in its heaps for reuse instead of returning them (only blocks past its mmap threshold,
// which it raises up to 32 MiB as blocks are freed, go back at once). On rockerArm subdivided to
// 643k vertices that was some 200 MB of the iterations' resident memory.
#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace cubist {

// Returns the free memory of every heap to the system (pages inside a heap too, not only at its
// end). Milliseconds at most; called once a set-up or a level is done, never per iteration.
inline void return_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace cubist
