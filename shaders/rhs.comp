#version 450
// The spokes-and-rims right-hand side, one vertex per invocation: b_v = sum over x of R_x h_vx
// (src/geometry/spokes_and_rims.h). A gather, so no atomics.
#extension GL_GOOGLE_include_directive : require
#include "layout.h"

layout(local_size_x = kWorkgroupSize) in;

layout(std430, binding = kBindingRhsTerms) readonly buffer RhsTerms { RotationTerm rhs_terms[]; };
layout(std430, binding = kBindingOffsets) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = kBindingRotations) readonly buffer Rotations0 { vec4 rotations0[]; };
layout(std430, binding = kBindingRotations1) readonly buffer Rotations1 { vec4 rotations1[]; };
layout(std430, binding = kBindingRotations2) readonly buffer Rotations2 { vec4 rotations2[]; };
layout(std430, binding = kBindingRhs) writeonly buffer Rhs { vec4 rhs[]; };
layout(push_constant) uniform Push { LocalStepPush push; };

void main() {
  uint v = push.vertex_first + gl_GlobalInvocationID.x;
  if (v >= push.vertex_end) return;
  uint base = push.vertex_count + 1u;  // the rhs offsets follow the edge offsets
  vec3 b = vec3(0.0);
  for (uint t = offsets[base + v] - push.rhs_base; t < offsets[base + v + 1u] - push.rhs_base; ++t) {
    RotationTerm term = rhs_terms[t];
    uint x = term.vertex;
    b += vec3(dot(rotations0[x].xyz, term.rest.xyz), dot(rotations1[x].xyz, term.rest.xyz),
              dot(rotations2[x].xyz, term.rest.xyz));
  }
  rhs[v] = vec4(b, 0.0);
}
