#version 450
// The local step for one vertex per invocation (DESIGN.md): gather S_pre from the vertex's
// spokes-and-rims terms and the current positions, fit R by ADMM from the warm start, write R and
// the new warm start, add the vertex's energy terms to its workgroup's partial sums.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "layout.h"
#include "svd3.glsl"

layout(local_size_x = kWorkgroupSize) in;

layout(std430, binding = kBindingEdgeTerms) readonly buffer EdgeTerms { EdgeTerm edge_terms[]; };
layout(std430, binding = kBindingOffsets) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = kBindingVertexData) readonly buffer VertexData { vec4 vertex_data[]; };
layout(std430, binding = kBindingPositions) readonly buffer Positions { vec4 positions[]; };
layout(std430, binding = kBindingState) buffer State { AdmmState state[]; };
layout(std430, binding = kBindingRotations) writeonly buffer Rotations0 { vec4 rotations0[]; };
layout(std430, binding = kBindingRotations1) writeonly buffer Rotations1 { vec4 rotations1[]; };
layout(std430, binding = kBindingRotations2) writeonly buffer Rotations2 { vec4 rotations2[]; };
layout(std430, binding = kBindingCovariance) writeonly buffer Covariance { vec4 covariance[]; };
layout(std430, binding = kBindingPartials) writeonly buffer Partials { Partial partials[]; };
layout(std430, binding = kBindingAxes) readonly buffer Axes { vec4 axes[]; };
layout(std430, binding = kBindingStyle) readonly buffer Style { vec4 style[]; };
layout(push_constant) uniform Push { LocalStepPush push; };

#include "admm.glsl"

vec4 style_element(uint index) { return style[index]; }

mat3 from_rows(vec4 r0, vec4 r1, vec4 r2) { return transpose(mat3(r0.xyz, r1.xyz, r2.xyz)); }

void main() {
  uint local = gl_GlobalInvocationID.x;  // index in this chunk's windows
  uint i = push.vertex_first + local;    // the vertex
  vec4 sums = vec4(0.0);
  vec2 residuals = vec2(0.0);
  uint iterations = 0u;
  if (i < push.vertex_end) {
    uint first = offsets[i] - push.edge_base, last = offsets[i + 1u] - push.edge_base;
    mat3 S_pre = mat3(0.0);
    for (uint t = first; t < last; ++t) {
      EdgeTerm term = edge_terms[t];
      vec3 e = positions[term.b].xyz - positions[term.a].xyz;
      S_pre += outerProduct(term.rest_weight.w * term.rest_weight.xyz, e);
    }
    AdmmState s = state[local];
    AdmmVariables v = AdmmVariables(s.z_rho.xyz, s.u.xyz, s.z_rho.w, from_rows(s.basis0, s.basis1, s.basis2));
    vec3 n = vertex_data[i].xyz;
    float style_weight = vertex_data[i].w;
    StyleFrame frame = StyleFrame(from_rows(axes[3u * local], axes[3u * local + 1u], axes[3u * local + 2u]),
                                  push.axis_weights.xyz, style_counts(push));
    float scale = s.u.w;  // per vertex: eps_abs and the bound on rho scale with it
    AdmmResult fit = fit_rotation_admm(S_pre, n, style_weight, v, admm_constants(push, scale), frame);
    mat3 R = fit.R;
    // ARAP_i term by term, as src/solver/local_step.h arap_vertex_energy (the expansion would cancel).
    float arap = 0.0;
    for (uint t = first; t < last; ++t) {
      EdgeTerm term = edge_terms[t];
      vec3 e = positions[term.b].xyz - positions[term.a].xyz;
      vec3 r = R * term.rest_weight.xyz - e;
      arap += 0.5 * term.rest_weight.w * dot(r, r);
    }
    vec3 y = transpose(frame.A) * (R * n);
    sums = vec4(arap, style_weight * style_norm(y, frame), float(fit.iterations),
                fit.converged ? 0.0 : 1.0);
    iterations = fit.iterations;
    residuals = vec2(fit.primal, fit.dual);

    mat3 Rt = transpose(R), St = transpose(S_pre), Vt = transpose(v.basis);
    rotations0[i] = vec4(Rt[0], 0.0);
    rotations1[i] = vec4(Rt[1], 0.0);
    rotations2[i] = vec4(Rt[2], 0.0);
    for (int r = 0; r < 3; ++r) covariance[3u * local + uint(r)] = vec4(St[r], 0.0);
    state[local] = AdmmState(vec4(v.z, v.rho), vec4(v.u, scale), vec4(Vt[0], 0.0), vec4(Vt[1], 0.0),
                         vec4(Vt[2], 0.0));
  }
  // Sums per subgroup, written by one of its invocations; the host adds them up in double.
  // Subgroup operations rather than a shared-memory tree: a barrier() makes llvmpipe switch
  // between the invocations of a workgroup, which cost more than the whole ADMM (see
  // docs/vulkan.md).
  vec4 total = subgroupAdd(sums);
  vec4 residual = vec4(subgroupAdd(residuals), subgroupMax(residuals));
  uint most = subgroupMax(iterations);
  if (subgroupElect())
    partials[(push.vertex_first / kWorkgroupSize + gl_WorkGroupID.x) * gl_NumSubgroups + gl_SubgroupID] =
        Partial(total, residual, most, 0u, 0u, 0u);
}
