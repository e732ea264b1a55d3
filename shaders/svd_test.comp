#version 450
// Test kernel: the GLSL SVD on a batch of matrices, for tests/test_vulkan.cpp to hold against the
// CPU SVD. Input and output matrices as three rows of vec4 each.
#extension GL_GOOGLE_include_directive : require
#include "layout.h"
#include "svd3.glsl"

layout(local_size_x = kWorkgroupSize) in;
layout(std430, binding = 0) readonly buffer Input { vec4 matrices[]; };
// Per matrix: rows of U, rows of V, sigma, rows of closest_rotation.
layout(std430, binding = 1) writeonly buffer Output { vec4 results[]; };
layout(push_constant) uniform Push { uint count; };

mat3 from_rows(uint base) {
  return transpose(mat3(matrices[base].xyz, matrices[base + 1u].xyz, matrices[base + 2u].xyz));
}

void write_rows(uint base, mat3 M) {
  mat3 T = transpose(M);
  for (int r = 0; r < 3; ++r) results[base + uint(r)] = vec4(T[r], 0.0);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= count) return;
  mat3 A = from_rows(3u * i);
  mat3 V = mat3(1.0);
  vec3 sigma;
  mat3 U = svd(A, V, sigma);
  mat3 V2 = mat3(1.0);
  mat3 R = closest_rotation(A, V2);
  write_rows(10u * i, U);
  write_rows(10u * i + 3u, V);
  results[10u * i + 6u] = vec4(sigma, 0.0);
  write_rows(10u * i + 7u, R);
}
