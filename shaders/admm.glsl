// The per-vertex ADMM of src/admm.h in GLSL, float precision, step for step.

// Soft thresholding with a threshold per component, k w.
vec3 shrink(vec3 x, float k, vec3 w) { return sign(x) * max(abs(x) - k * w, 0.0); }

struct AdmmResult {
  mat3 R;
  uint iterations;
  bool converged;
  float primal, dual;  // last residuals r and s
};

// A: the cube's axes (columns), W: per-axis weights; z = A^T R n (src/admm.h).
AdmmResult fit_rotation_admm(mat3 S_pre, vec3 n, float cubic_weight, inout vec3 z, inout vec3 u,
                             inout float rho, inout mat3 basis, uint max_iterations,
                             float eps_abs, float eps_rel, float mu, float tau, mat3 A, vec3 W) {
  AdmmResult result = AdmmResult(mat3(1.0), 0u, false, 0.0, 0.0);
  for (uint k = 0u; k < max_iterations; ++k) {
    mat3 S = S_pre + rho * outerProduct(n, A * (z - u));
    mat3 R = closest_rotation(S, basis);
    vec3 Rn = transpose(A) * (R * n);
    vec3 z_old = z;
    z = shrink(Rn + u, cubic_weight / rho, W);
    u += Rn - z;
    float r_norm = length(z - Rn);
    float s_norm = rho * length(z - z_old);
    if (r_norm > mu * s_norm) {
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
