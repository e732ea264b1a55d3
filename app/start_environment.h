/* What the solver needs set before its libraries load, in one place for the two programs that set
 * it: the launcher (app/launcher.c) and the engine started directly (app/cubist.cpp, which says
 * why each setting is there). C and C++ alike. */
#pragma once

#include <stdlib.h>

/* Sets each of the settings the user has not chosen; nonzero when it set any. */
static inline int set_start_environment(void) {
  int set = 0;
  if (!getenv("OMP_WAIT_POLICY") && !getenv("GOMP_SPINCOUNT")) {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    set = 1;
  }
  if (!getenv("GLIBC_TUNABLES")) {
    setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1:glibc.malloc.arena_max=1:glibc.malloc.top_pad=16777216:"
           "glibc.malloc.mmap_threshold=33554432", 1);
    set = 1;
  }
  return set;
}
