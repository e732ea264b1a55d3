// Flat per-vertex edge lists for the local step and the right-hand side of the global step.
#pragma once

#include <array>
#include <vector>

#include <Eigen/SparseCore>

#include "geometry/cotmatrix.h"
#include "cubist/mesh.h"

namespace cubist {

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
// Terms of vertex i are terms[offsets[i] .. offsets[i+1]).
struct SpokesAndRims {
  std::vector<int> offsets;
  std::vector<EdgeTerm> terms;
  Vertices rest;  // the rest positions the terms' edges join
};

// L is the cotangent Laplacian of (V, F), which supplies w_ab = -L(a, b). V becomes `rest`.
SpokesAndRims spokes_and_rims(Vertices V, const Faces& F, const Eigen::SparseMatrix<double>& L);

// The spokes-and-rims right-hand side as a gather over vertex rotations. DESIGN.md writes it per
// face: b_v = sum over faces f at v of Rbar_f g_vf, with Rbar_f the mean of the rotations of f's
// corners and g_vf = c_in d_in - c_out d_out for the edge of f that ends at v (in) and the one
// that starts at v (out), c = C(f, opposite corner). Expanding Rbar_f gives the same sum as
// b_v = sum over x of R_x h_vx with h_vx = sum over the faces f holding both v and x of g_vf / 3:
// about 7 terms per vertex (v and its neighbours), and no per-face rotations to form and store.
// Vertex v's terms are [offsets[v] .. offsets[v+1]), term t being x = vertex[t] with h_vx =
// rest[t]. Two arrays: one of {int, double[3]} is padded to 32 bytes, an eighth of it unused
// (28 MB at a million vertices).
struct RhsGather {
  std::vector<int> offsets;
  std::vector<int> vertex;
  std::vector<std::array<double, 3>> rest;
};
RhsGather rhs_gather(const Vertices& V, const Faces& F, const FaceWeights& C);

// b_v = sum over x of R_x h_vx: libigl's arap_rhs for spokes and rims applied to the rotations,
// one independent gather per vertex.
void arap_rhs(const RhsGather& gather, const std::vector<Eigen::Matrix3d>& R, Vertices& b);

}  // namespace cubist
