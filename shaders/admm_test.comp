#version 450
// Test kernel: the GLSL ADMM (admm.glsl) on a batch of single-vertex problems, for
// tests/test_vulkan_admm.cpp to hold against src/solver/admm.h. Per case, input: rows of S_pre, n with
// the style weight, the warm start (layout.h's AdmmState, w of u the vertex's factor) and rows of
// the axes; output: rows of R, the state after, and (iterations, converged, r, s).
#extension GL_GOOGLE_include_directive : require
#include "layout.h"
#include "svd3.glsl"

layout(local_size_x = kWorkgroupSize) in;
layout(std430, binding = 0) readonly buffer Cases { vec4 cases[]; };  // 12 vec4 per case
layout(std430, binding = 1) writeonly buffer Results { vec4 results[]; };  // 9 vec4 per case
layout(std430, binding = 2) readonly buffer Style { vec4 style[]; };
layout(push_constant) uniform Push { LocalStepPush push; };  // vertex_count: the number of cases

#include "admm.glsl"

vec4 style_element(uint index) { return style[index]; }

mat3 from_rows(uint base) { return transpose(mat3(cases[base].xyz, cases[base + 1u].xyz, cases[base + 2u].xyz)); }

void write_rows(uint base, mat3 M) {
  mat3 T = transpose(M);
  for (int r = 0; r < 3; ++r) results[base + uint(r)] = vec4(T[r], 0.0);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= push.vertex_count) return;
  uint in_base = 12u * i, out_base = 9u * i;
  vec4 normal = cases[in_base + 3u], z_rho = cases[in_base + 4u], u = cases[in_base + 5u];
  AdmmVariables v = AdmmVariables(z_rho.xyz, u.xyz, z_rho.w, from_rows(in_base + 6u));
  StyleFrame frame = StyleFrame(from_rows(in_base + 9u), push.axis_weights.xyz, style_counts(push));
  AdmmResult fit =
      fit_rotation_admm(from_rows(in_base), normal.xyz, normal.w, v, admm_constants(push, u.w), frame);
  write_rows(out_base, fit.R);
  results[out_base + 3u] = vec4(v.z, v.rho);
  results[out_base + 4u] = vec4(v.u, 0.0);
  write_rows(out_base + 5u, v.basis);
  results[out_base + 8u] = vec4(float(fit.iterations), fit.converged ? 1.0 : 0.0, fit.primal, fit.dual);
}
