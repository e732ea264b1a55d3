// Meshes cubist makes itself: samples for the README and test inputs with known properties.
#pragma once

#include <string>
#include <vector>

#include "cubist/mesh.h"

namespace cubist {

// A unit sphere: the icosahedron subdivided `levels` times, vertices projected to the sphere.
// 10 * 4^levels + 2 vertices.
TriangleMesh icosphere(int levels);

// A torus around the z axis with tube radius `minor` and centre-line radius 1.
TriangleMesh torus(int segments_around, int segments_tube, double minor = 0.4);

// A deterministic lumpy sphere, an organic shape that cubifies visibly: an icosphere whose radius
// varies with a few low-frequency waves.
TriangleMesh blob(int levels);

// A sphere made of the six faces of a cube, each an n by n grid, projected outward, with bumps
// at seven scales displacing it along its radius: the finest about one edge long and as high,
// the coarsest a few lumps over the whole shape. Detail no coarse mesh keeps, for measuring
// coarse-to-fine solves on meshes that are not subdivisions. 6 n^2 + 2 vertices.
TriangleMesh bumpy_sphere(int n);

// A flat n by n grid of squares in the z = 0 plane over [0, 1]^2, each split along a diagonal.
TriangleMesh grid(int n);

// `m` with each vertex moved in its tangent plane by a uniform random fraction in [0, max_fraction]
// of its mean edge length, in a random direction (seeded, so the same mesh every run): a mesh
// full of obtuse triangles on almost the same surface, as scans and remeshers make them.
TriangleMesh jittered(const TriangleMesh& m, double max_fraction, unsigned seed);

// The shapes above by name ("sphere", "torus", "blob", "bumpy", "grid") at a detail level (for
// bumpy, n = 4 * 2^detail), or with about `vertices` vertices where that is > 0 (bumpy only);
// throws InputError for an unknown name.
TriangleMesh sample_mesh(const std::string& name, int detail, long vertices = 0);
std::vector<std::string> sample_mesh_names();

}  // namespace cubist
