#version 450
// The spokes-and-rims right-hand side, one vertex per invocation: b_v = sum over x of R_x h_vx
// (src/spokes_and_rims.h). A gather, so no atomics.
#extension GL_GOOGLE_include_directive : require
#include "layout.h"

layout(local_size_x = kWorkgroupSize) in;

layout(std430, binding = kBindingRhsTerms) readonly buffer RhsTerms { RotationTerm rhs_terms[]; };
layout(std430, binding = kBindingOffsets) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = kBindingRotations) readonly buffer Rotations { vec4 rotations[]; };
layout(std430, binding = kBindingRhs) writeonly buffer Rhs { vec4 rhs[]; };
layout(push_constant) uniform Push { LocalStepPush push; };

void main() {
  uint v = gl_GlobalInvocationID.x;
  if (v >= push.vertex_count) return;
  uint base = push.vertex_count + 1u;  // the rhs offsets follow the edge offsets
  vec3 b = vec3(0.0);
  for (uint t = offsets[base + v]; t < offsets[base + v + 1u]; ++t) {
    RotationTerm term = rhs_terms[t];
    uint x = term.vertex;
    b += vec3(dot(rotations[3u * x].xyz, term.rest.xyz), dot(rotations[3u * x + 1u].xyz, term.rest.xyz),
              dot(rotations[3u * x + 2u].xyz, term.rest.xyz));
  }
  rhs[v] = vec4(b, 0.0);
}
