// What OFF's text shares with a plain ASCII PLY. Internal to the library.
#pragma once

#include <string>

#include "cubist/mesh_io.h"
#include "io/atomic_file.h"

namespace cubist {

// "x y z" (and the row of `more`) per vertex, then "k i0 i1 ..." per polygon (0-based): the body
// of an OFF file and of a plain ASCII PLY, appended to `out` and passed on a piece at a time.
void write_vertex_and_polygon_lines(const MeshFile& mesh, const Vertices& U, const Eigen::MatrixXd& more,
                                    PieceBuffer& out);

}  // namespace cubist
