// `cubist bench --solve-study`: the global step alone on subdivided meshes: its set-up (ordering
// and factorisation), the stored factor and the solve's time per iteration on one and two threads.
#pragma once

#include <string>
#include <vector>

#include "cubist/mesh.h"

namespace cubist::cli {

void run_solve_study(const TriangleMesh& base, const std::string& name, const std::vector<int>& levels);

}  // namespace cubist::cli
