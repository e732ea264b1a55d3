// Edge weights that stay non-negative on meshes full of obtuse triangles (scans, decimated
// meshes), so that the ARAP term stays a sum of non-negative terms.
//
// The intrinsic Delaunay triangulation (Bobenko and Springborn 2007; as Sharp, Soliman and Crane
// 2019 compute it): edges whose two opposite angles sum to more than pi are flipped, on edge
// lengths alone, until none is left. The surface and its vertices do not change, only which
// vertex pairs the triangles join; every new edge still joins two mesh vertices, so the
// spokes-and-rims terms keep their meaning with the chord between them as the rest edge. Its
// cotangent weights are non-negative by construction.
#pragma once

#include "geometry/cotmatrix.h"
#include "cubist/mesh.h"
#include "cubist/options.h"

namespace cubist {

struct IntrinsicTriangulation {
  Faces F;        // triangles over the mesh's vertices (as many as the input's)
  FaceWeights C;  // half-cotangent weights of those triangles, from their intrinsic lengths
  int flips = 0;  // edges flipped
};

// Flips the interior manifold edges of (V, F) until every one is Delaunay. Boundary and
// non-manifold edges, and flips that would join a vertex to itself, are left alone, so their
// weights can stay negative where such an edge's one angle is obtuse.
IntrinsicTriangulation intrinsic_delaunay(const Vertices& V, const Faces& F);

struct EdgeWeights {
  WeightScheme scheme = WeightScheme::cotan;
  Faces F;           // the triangles the weights are on: the mesh's, or the intrinsic ones
  FaceWeights C;     // per face and corner, half the cotangent (clamped at 0 unless cotan)
  int negative = 0;  // edges of the mesh's own cotangent weights that are negative
  int flips = 0;     // intrinsic edge flips
};
EdgeWeights edge_weights(const Vertices& V, const Faces& F, Weights requested);

// Edges whose cotangent weight, summed over their faces, is negative.
int negative_weights(const Faces& F, const FaceWeights& C);

}  // namespace cubist
