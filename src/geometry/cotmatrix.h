// Cotangent weights and the cotangent Laplacian.
#pragma once

#include <Eigen/SparseCore>

#include "cubist/mesh.h"

namespace cubist {

// #F by 3 half-cotangent weights: C(f, k) = 1/2 cot of the angle at corner k of face f, which is
// the weight of the edge opposite that corner, (F(f, k+1), F(f, k+2)).
// A face whose area is zero to working precision gets weight 0 on all three edges: its angles are
// undefined and would otherwise put inf or NaN into the system.
using FaceWeights = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
FaceWeights cotangent_weights(const Vertices& V, const Faces& F);

// true where the face has (numerically) zero area; such faces carry no weight anywhere.
bool is_degenerate_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// #V by #V positive semi-definite cotangent Laplacian: L(a, b) = -w_ab for an edge,
// L(a, a) = sum_b w_ab, with w_ab = the sum of C over the faces sharing edge ab.
// (libigl's cotmatrix has the opposite sign.)
Eigen::SparseMatrix<double> cotangent_laplacian(int vertex_count, const Faces& F, const FaceWeights& C);

}  // namespace cubist
