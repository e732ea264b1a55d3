// The order in which the solver keeps a mesh's vertices. Every pass of an iteration (the
// covariances, the right-hand side, the energy) walks the vertices in order and gathers each
// one's neighbours; where the file numbers its vertices without regard to where they are
// (midpoint subdivision appends each edge's new vertex at the end, exporters and welders shuffle
// them), those gathers miss the caches on almost every neighbour. Sorted along a space-filling
// curve, neighbours sit a few cache lines apart whatever the file's numbering, and the result no
// longer depends on it (up to rounding).
#pragma once

#include <vector>

#include "cubist/mesh.h"

namespace cubist {

class VertexRenumbering {
public:
  VertexRenumbering() = default;  // the identity, for any size
  // input_of[k]: the input index of the solver's vertex k (a permutation of 0 .. n-1).
  explicit VertexRenumbering(std::vector<int> input_of);

  int internal(int input_vertex) const { return identity() ? input_vertex : internal_of_[input_vertex]; }
  int input(int internal_vertex) const { return identity() ? internal_vertex : input_of_[internal_vertex]; }
  bool identity() const { return input_of_.empty(); }

  // Per-vertex rows (#V of them), from the input's order to the solver's and back.
  template <class Rows>
  Rows to_internal(const Rows& rows) const {
    return gather(rows, input_of_);
  }
  template <class Rows>
  Rows to_input(const Rows& rows) const {
    return gather(rows, internal_of_);
  }
  // Faces keep their order; their corners are renamed.
  Faces faces_to_internal(const Faces& F) const { return rename(F, internal_of_); }
  Faces faces_to_input(const Faces& F) const { return rename(F, input_of_); }

private:
  template <class T>
  static std::vector<T> gather(const std::vector<T>& rows, const std::vector<int>& from) {
    if (from.empty()) return rows;
    std::vector<T> out(rows.size());
    for (size_t k = 0; k < rows.size(); ++k) out[k] = rows[from[k]];
    return out;
  }
  template <class Derived>
  static typename Derived::PlainObject gather(const Eigen::DenseBase<Derived>& rows,
                                              const std::vector<int>& from) {
    if (from.empty()) return rows;
    typename Derived::PlainObject out(rows.rows(), rows.cols());
    for (Eigen::Index k = 0; k < rows.rows(); ++k) out.row(k) = rows.row(from[k]);
    return out;
  }
  static Faces rename(const Faces& F, const std::vector<int>& to);

  std::vector<int> input_of_, internal_of_;
};

// Vertices sorted by their cell along a Morton curve over the bounding box (2^21 cells an axis),
// ties in input order. The identity for meshes of under two vertices, with non-finite
// coordinates (which the solver refuses with its own message) or a bounding box too large for a
// double.
VertexRenumbering spatial_order(const Vertices& V);

}  // namespace cubist
