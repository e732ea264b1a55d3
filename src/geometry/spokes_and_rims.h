// Flat per-vertex edge lists for the local step and the right-hand side of the global step.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/SparseCore>

#include "geometry/cotmatrix.h"
#include "cubist/mesh.h"

namespace cubist {

// Vertex v's ring: v and every vertex that shares a face with it, ascending, at
// vertex[offsets[v] .. offsets[v+1]). The right-hand side's terms are its entries, and the edge
// sets name their ends by their places in it: one list serves both (at a million vertices each
// copy of it is 32 MB).
struct VertexRings {
  std::vector<int> offsets;
  std::vector<int> vertex;
  int size(int v) const { return offsets[v + 1] - offsets[v]; }
  const int* of(int v) const { return vertex.data() + offsets[v]; }
};
VertexRings vertex_rings(int vertex_count, const Faces& F);

// One rest edge of a vertex's spokes-and-rims set, b - a with weight w. The rest edge itself is
// read from SpokesAndRims::rest where it is needed: at about 12 terms a vertex, storing w d too
// would triple the set's size, and at a million vertices that is a third of a gigabyte.
struct EdgeTerm {
  int a, b;
  double weight;
};

// Vertex i's edge set E_i: the three edges of every face incident to i, each with the full
// cotangent weight w_ab of its edge (as the authors' local step has it). A spoke (i, j) occurs
// once in each of its two faces with opposite directions; since d e^T is the same for both
// directions, the two copies are merged into one term of weight 2 w_ij. That leaves about 12
// terms per vertex instead of 18 and changes no sum.
// Terms of vertex i are [offsets[i] .. offsets[i+1]); term(i, t) gives one whole. Both ends of
// every term are in i's ring, so a term names them by their places there, a byte each: 10 bytes
// a term instead of 16 (60 MB less at a million vertices). A vertex whose ring has more places
// than a byte counts (the hub of a fan of over 255 triangles) has its terms' ends as vertex
// indices in `wide_ends` instead.
struct SpokesAndRims {
  std::shared_ptr<const VertexRings> rings;
  std::vector<int> offsets;
  std::vector<double> weight;                        // per term
  std::vector<std::array<std::uint8_t, 2>> ends;     // per term: a's and b's places in i's ring
  std::vector<std::pair<int, std::size_t>> wide;     // (vertex, its first entry in wide_ends), ascending
  std::vector<std::array<int, 2>> wide_ends;         // a and b of the wide vertices' terms
  Vertices rest;  // the rest positions the terms' edges join

  static constexpr int narrow_ring = 256;
  bool is_wide(int i) const { return rings->size(i) > narrow_ring; }
  // Where vertex i's terms' ends start in wide_ends, when it is wide: term t's at that plus
  // t - offsets[i].
  std::size_t wide_first(int i) const;
  const std::array<int, 2>* wide_ends_of(int i) const { return wide_ends.data() + wide_first(i); }
  EdgeTerm term(int i, int t) const;
};

// L is the cotangent Laplacian of (V, F), which supplies w_ab = -L(a, b). V becomes `rest`.
// `rings`: vertex_rings(V.rows(), F) where the caller has it (the right-hand side's), else made.
SpokesAndRims spokes_and_rims(Vertices V, const Faces& F, const Eigen::SparseMatrix<double>& L,
                              std::shared_ptr<const VertexRings> rings = nullptr);

// The spokes-and-rims right-hand side as a gather over vertex rotations. DESIGN.md writes it per
// face: b_v = sum over faces f at v of Rbar_f g_vf, with Rbar_f the mean of the rotations of f's
// corners and g_vf = c_in d_in - c_out d_out for the edge of f that ends at v (in) and the one
// that starts at v (out), c = C(f, opposite corner). Expanding Rbar_f gives the same sum as
// b_v = sum over x of R_x h_vx with h_vx = sum over the faces f holding both v and x of g_vf / 3:
// about 7 terms per vertex (v and its neighbours), and no per-face rotations to form and store.
// Vertex v's terms are its ring's entries: term t is x = rings->vertex[t] with h_vx = rest[t].
struct RhsGather {
  std::shared_ptr<const VertexRings> rings;
  std::vector<std::array<double, 3>> rest;
};
// Its rings are vertex_rings(V.rows(), F), made on the way.
RhsGather rhs_gather(const Vertices& V, const Faces& F, const FaceWeights& C);

// b_v = sum over x of R_x h_vx: libigl's arap_rhs for spokes and rims applied to the rotations,
// one independent gather per vertex.
void arap_rhs(const RhsGather& gather, const std::vector<Eigen::Matrix3d>& R, Eigen::Ref<Vertices> b);

}  // namespace cubist
