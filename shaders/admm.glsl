// The per-vertex ADMM of src/admm.h in GLSL, float precision, step for step.

// Soft thresholding with a threshold per component, k w.
vec3 shrink(vec3 x, float k, vec3 w) { return sign(x) * max(abs(x) - k * w, 0.0); }

// The nearest point to x of t P, P the style polyhedron (src/polyhedral_style.h, step for step).
// `style` and `push` are the including shader's style buffer and push constants.
vec3 project_onto_scaled(vec3 x, float t) {
  bool inside = true;
  float best = uintBitsToFloat(0x7f800000u);  // +infinity
  vec3 nearest = x;
  uint sides = push.style_sides;
  uint side_base = push.style_faces;
  for (uint m = 0u; m < push.style_faces; ++m) {
    vec4 face = style[m];
    float excess = dot(face.xyz, x) - t * face.w;
    inside = inside && excess <= 0.0;
    vec3 q = x - excess * face.xyz;
    bool on_face = excess > 0.0;
    for (uint j = 0u; j < sides; ++j) {
      vec4 side = style[side_base + m * sides + j];
      on_face = on_face && dot(side.xyz, q) <= t * side.w;
    }
    if (on_face && excess * excess < best) {
      best = excess * excess;
      nearest = q;
    }
  }
  uint edge_base = side_base + push.style_faces * sides;
  for (uint k = 0u; k < push.style_edges; ++k) {
    vec4 start = style[edge_base + 2u * k];
    vec4 direction = style[edge_base + 2u * k + 1u];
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
float support(vec3 y) {
  uint vertex_base = push.style_faces * (1u + push.style_sides) + 2u * push.style_edges;
  float best = uintBitsToFloat(0xff800000u);  // -infinity
  for (uint k = 0u; k < push.style_vertices; ++k) best = max(best, dot(style[vertex_base + k].xyz, y));
  return best;
}

// The z-step: the weighted cube's soft thresholding, or the style's x - proj_{tP}(x).
vec3 cubic_shrink(vec3 x, float t, vec3 W) {
  return push.style_faces == 0u ? shrink(x, t, W) : x - project_onto_scaled(x, t);
}

// The cubic term's value per unit lambda a.
float cubic_norm(vec3 y, vec3 W) { return push.style_faces == 0u ? dot(W, abs(y)) : support(y); }

struct AdmmResult {
  mat3 R;
  uint iterations;
  bool converged;
  float primal, dual;  // last residuals r and s
};

// A: the cube's axes (columns), W: per-axis weights; z = A^T R n (src/admm.h).
AdmmResult fit_rotation_admm(mat3 S_pre, vec3 n, float style_weight, inout vec3 z, inout vec3 u,
                             inout float rho, inout mat3 basis, uint max_iterations,
                             float eps_abs, float eps_rel, float mu, float tau, float rho_max,
                             mat3 A, vec3 W) {
  AdmmResult result = AdmmResult(mat3(1.0), 0u, false, 0.0, 0.0);
  for (uint k = 0u; k < max_iterations; ++k) {
    mat3 S = S_pre + rho * outerProduct(n, A * (z - u));
    mat3 R = closest_rotation(S, basis);
    vec3 Rn = transpose(A) * (R * n);
    vec3 z_old = z;
    z = cubic_shrink(Rn + u, style_weight / rho, W);
    u += Rn - z;
    float r_norm = length(z - Rn);
    float s_norm = rho * length(z - z_old);
    if (r_norm > mu * s_norm && rho * tau <= rho_max) {
      rho *= tau;
      u /= tau;
    } else if (s_norm > mu * r_norm) {
      rho /= tau;
      u *= tau;
    }
    float eps_primal = sqrt(6.0) * eps_abs + eps_rel * max(length(Rn), length(z));
    float eps_dual = sqrt(3.0) * eps_abs + eps_rel * length(rho * u);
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
