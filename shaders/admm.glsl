// The per-vertex ADMM of src/solver/admm.h in GLSL, float precision, step for step. Self-contained: it
// reads nothing of its includer but style_element(), declared here and defined by the includer,
// which owns the style buffer (layout.h's LocalStepPush gives its order).

vec4 style_element(uint index);

// src/solver/admm.h's AdmmParameters, with eps_abs and rho_max already times the vertex's factor.
struct AdmmConstants {
  uint max_iterations;
  float eps_abs, eps_rel, mu, tau, rho_max;
};

// How many faces, side planes per face, edges and vertices the style polyhedron has in the style
// buffer; no faces: the cube, in closed form with the axis weights.
struct StyleCounts {
  uint faces, sides, edges, vertices;
};

// src/solver/admm.h's StyleFrameOf: A the axes (columns), W per-axis weights (cube only).
struct StyleFrame {
  mat3 A;
  vec3 W;
  StyleCounts counts;
};

// What a vertex keeps between outer iterations (src/solver/admm.h's AdmmVariables).
struct AdmmVariables {
  vec3 z, u;
  float rho;
  mat3 basis;
};

struct AdmmResult {
  mat3 R;
  uint iterations;
  bool converged;
  float primal, dual;  // last residuals r and s
};

// Soft thresholding with a threshold per component, k w.
vec3 shrink(vec3 x, float k, vec3 w) { return sign(x) * max(abs(x) - k * w, 0.0); }

// The nearest point to x of t P, P the style polyhedron (src/geometry/polyhedral_style.h, step for step).
vec3 project_onto_scaled(vec3 x, float t, StyleCounts counts) {
  bool inside = true;
  float best = uintBitsToFloat(0x7f800000u);  // +infinity
  vec3 nearest = x;
  uint side_base = counts.faces;
  for (uint m = 0u; m < counts.faces; ++m) {
    vec4 face = style_element(m);
    float excess = dot(face.xyz, x) - t * face.w;
    inside = inside && excess <= 0.0;
    vec3 q = x - excess * face.xyz;
    bool on_face = excess > 0.0;
    for (uint j = 0u; j < counts.sides; ++j) {
      vec4 side = style_element(side_base + m * counts.sides + j);
      on_face = on_face && dot(side.xyz, q) <= t * side.w;
    }
    if (on_face && excess * excess < best) {
      best = excess * excess;
      nearest = q;
    }
  }
  uint edge_base = side_base + counts.faces * counts.sides;
  for (uint k = 0u; k < counts.edges; ++k) {
    vec4 start = style_element(edge_base + 2u * k);
    vec4 direction = style_element(edge_base + 2u * k + 1u);
    float s = clamp(dot(direction.xyz, x - t * start.xyz) * direction.w, 0.0, t);
    vec3 p = t * start.xyz + s * direction.xyz;
    float d2 = dot(x - p, x - p);
    if (d2 < best) {
      best = d2;
      nearest = p;
    }
  }
  return inside ? x : nearest;
}

// h_P(y): the largest of y's dot products with P's vertices.
float support(vec3 y, StyleCounts counts) {
  uint vertex_base = counts.faces * (1u + counts.sides) + 2u * counts.edges;
  float best = uintBitsToFloat(0xff800000u);  // -infinity
  for (uint k = 0u; k < counts.vertices; ++k) best = max(best, dot(style_element(vertex_base + k).xyz, y));
  return best;
}

// The z-step: the weighted cube's soft thresholding, or the style's x - proj_{tP}(x).
vec3 style_shrink(vec3 x, float t, StyleFrame frame) {
  return frame.counts.faces == 0u ? shrink(x, t, frame.W) : x - project_onto_scaled(x, t, frame.counts);
}

// The style term's value per unit lambda a at y = A^T R n.
float style_norm(vec3 y, StyleFrame frame) {
  return frame.counts.faces == 0u ? dot(frame.W, abs(y)) : support(y, frame.counts);
}

// Runs ADMM from `v` and returns the last rotation iterate, also when the iteration cap is hit;
// z = A^T R n lives in the style's frame (src/solver/admm.h).
AdmmResult fit_rotation_admm(mat3 S_pre, vec3 n, float style_weight, inout AdmmVariables v,
                             AdmmConstants p, StyleFrame frame) {
  // Each Jacobi rotation of the warm start rounds it off orthogonality by about 1e-7 in float;
  // carried over every iteration of every local step it would drift without bound, and R = V U^T
  // with it. Made orthonormal again once per vertex and local step, it drifts by at most the
  // iteration cap's worth (the double path needs none of this).
  v.basis = orthonormalised(v.basis);
  AdmmResult result = AdmmResult(mat3(1.0), 0u, false, 0.0, 0.0);
  for (uint k = 0u; k < p.max_iterations; ++k) {
    mat3 S = S_pre + v.rho * outerProduct(n, frame.A * (v.z - v.u));
    mat3 R = closest_rotation(S, v.basis);
    vec3 Rn = transpose(frame.A) * (R * n);
    vec3 z_old = v.z;
    v.z = style_shrink(Rn + v.u, style_weight / v.rho, frame);
    v.u += Rn - v.z;
    float r_norm = length(v.z - Rn);
    float s_norm = v.rho * length(v.z - z_old);
    if (r_norm > p.mu * s_norm && v.rho * p.tau <= p.rho_max) {
      v.rho *= p.tau;
      v.u /= p.tau;
    } else if (s_norm > p.mu * r_norm) {
      v.rho /= p.tau;
      v.u *= p.tau;
    }
    float eps_primal = sqrt(6.0) * p.eps_abs + p.eps_rel * max(length(Rn), length(v.z));
    float eps_dual = sqrt(3.0) * p.eps_abs + p.eps_rel * length(v.rho * v.u);
    result.R = R;
    result.iterations = k + 1u;
    result.primal = r_norm;
    result.dual = s_norm;
    if (r_norm < eps_primal && s_norm < eps_dual) {
      result.converged = true;
      break;
    }
  }
  return result;
}

// The push constants' ADMM constants and style counts, eps_abs and rho_max scaled by the vertex's
// factor.
AdmmConstants admm_constants(LocalStepPush push, float scale) {
  return AdmmConstants(push.max_iterations, push.eps_abs * scale, push.eps_rel, push.mu, push.tau,
                       push.rho_max * scale);
}

StyleCounts style_counts(LocalStepPush push) {
  return StyleCounts(push.style_faces, push.style_sides, push.style_edges, push.style_vertices);
}
