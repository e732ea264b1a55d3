// Shared between C++ (host/) and GLSL (shaders/): binding numbers, workgroup size and the
// layouts of every buffer element and push-constant block. std430 throughout, with vec4 rather
// than vec3 in arrays (a bare vec3 array element is padded to 16 bytes in std430 but not in C++).
// The host side static_asserts the sizes and offsets.
#ifndef CUBIST_SHADERS_LAYOUT_H
#define CUBIST_SHADERS_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
namespace cubist::gpu {
using uint = std::uint32_t;
struct vec4 {
  float x, y, z, w;
};
struct uvec4 {
  uint x, y, z, w;
};
struct mat4 {
  float m[16];  // column-major, as GLSL reads it
};
#define CUBIST_CONST inline constexpr
#else
#define CUBIST_CONST const
#endif

CUBIST_CONST uint kWorkgroupSize = 64;

// Descriptor bindings of the one descriptor set both kernels share.
CUBIST_CONST uint kBindingEdgeTerms = 0;     // EdgeTerm[], vertex i's at [edge_offset(i), edge_offset(i+1))
CUBIST_CONST uint kBindingRhsTerms = 1;      // RotationTerm[], likewise with rhs_offset
CUBIST_CONST uint kBindingOffsets = 2;       // uint[2n+2]: edge offsets (n+1), then rhs offsets (n+1)
CUBIST_CONST uint kBindingVertexData = 3;    // vec4[n]: rest normal xyz, cubic weight lambda_i a_i
CUBIST_CONST uint kBindingPositions = 4;     // vec4[n]: current positions xyz (uploaded each iteration)
CUBIST_CONST uint kBindingState = 5;         // AdmmState[n]: the warm start, kept on the device
CUBIST_CONST uint kBindingRotations = 6;     // vec4[n]: row 0 of each R_i (rows 1, 2: 12, 13)
CUBIST_CONST uint kBindingCovariance = 7;    // vec4[3n]: rows of S_pre_i (read back by tests only)
CUBIST_CONST uint kBindingRhs = 8;           // vec4[n]: b_v xyz (downloaded each iteration)
CUBIST_CONST uint kBindingPartials = 9;      // Partial[workgroups * subgroups per workgroup]
CUBIST_CONST uint kBindingAxes = 10;         // vec4[3n]: rows of each vertex's cube axes A_i
CUBIST_CONST uint kBindingStyle = 11;        // vec4[]: the style polyhedron (see LocalStepPush)
CUBIST_CONST uint kBindingRotations1 = 12;   // vec4[n]: row 1 of each R_i
CUBIST_CONST uint kBindingRotations2 = 13;   // vec4[n]: row 2 of each R_i
CUBIST_CONST uint kBindingCount = 14;

// A mesh whose arrays exceed the device's maxStorageBufferRange runs in chunks of vertices, each
// dispatch binding windows of the large buffers: the per-vertex arrays a vertex alone reads and
// writes (state, axes, covariance) start at the chunk's first vertex, the term arrays at
// edge_base / rhs_base (a vertex's terms are at offsets[i] - edge_base in its window). Arrays
// read at any vertex (positions, vertex data, offsets, the rotation rows, b) are bound whole.
// Chunks start at multiples of kWorkgroupSize, so every window starts on a 1 KiB boundary.

// One term of vertex i's spokes-and-rims set: rest edge d = v_b - v_a and its weight w.
struct EdgeTerm {
  vec4 rest_weight;  // xyz d, w the weight
  uint a, b, pad0, pad1;
};

// One term of the right-hand side gather: b_v += R_x h_vx.
struct RotationTerm {
  vec4 rest;  // xyz h_vx
  uint vertex, pad0, pad1, pad2;
};

struct AdmmState {
  vec4 z_rho;   // xyz z, w rho
  vec4 u;       // xyz u, w the vertex's factor on eps_abs and rho_max (src/solver/local_step.h admm_scale)
  vec4 basis0;  // rows of the last SVD's V, the warm start of the next
  vec4 basis1;
  vec4 basis2;
};

// What a subgroup's vertices add up to: ARAP and cubic energy, ADMM iterations (sum, max), how
// many vertices hit the iteration cap, and their last ADMM residuals.
struct Partial {
  vec4 sums;       // x arap, y the style term, z iterations, w capped
  vec4 residuals;  // last ADMM residuals: x sum of r, y sum of s, z max r, w max s
  uint max_iterations, pad0, pad1, pad2;
};

// The style buffer holds, one after the other: style_faces faces (xyz unit normal, w distance),
// style_faces * style_sides neighbour planes of each face's sides (likewise), style_edges edges
// as two vec4 each (xyz start; xyz direction, w 1 / its squared length) and style_vertices
// vertices (xyz). No faces: the cube, in closed form with axis_weights.
struct LocalStepPush {
  vec4 axis_weights;  // W of src/solver/admm.h; the axes A_i come per vertex (kBindingAxes)
  uint vertex_count;
  uint max_iterations;
  float eps_abs;
  float eps_rel;
  float mu;
  float tau;
  uint style_faces;
  uint style_sides;
  uint style_edges;
  uint style_vertices;
  float rho_max;  // the bound on rho, times the vertex's factor (infinite: none)
  uint vertex_first, vertex_end;  // this dispatch's vertices (a chunk of all vertex_count)
  uint edge_base, rhs_base;       // the first term in the bound windows of the term arrays
  uint pad0;
};

// The push constants of the mesh pipeline (render.vert, render.frag): 96 bytes of the 128 that
// every device has.
struct MeshPush {
  mat4 view_projection;
  vec4 light;   // xyz: the direction toward the light, in world space
  uvec4 flags;  // x: 1 for smooth shading, y: 1 to draw edges
};

#ifdef __cplusplus
}  // namespace cubist::gpu
#endif
#endif
