// The 3x3 SVD of src/util/svd3.h in GLSL, float precision: the same step functions in the same order
// (jacobi_rotate, orthogonalise_columns, sort_pair, sort_singular_values, givens_zero, qr_givens,
// svd, closest_rotation). GLSL matrices are column-major: M[c] is column c and M[c][r] the entry
// in row r, column c, written M(r, c) in the C++ comments.

const int MAX_JACOBI_SWEEPS = 6;
// Float: the double path uses 1e-14. Columns count as orthogonal at |cos| < 1e-6.
const float JACOBI_TOLERANCE = 1e-6;

// Rotates columns p and q of M (and of V) so that they become orthogonal; false where they
// already were orthogonal to sqrt(tolerance), so that this sweep leaves them orthogonal to the
// tolerance.
bool jacobi_rotate(inout mat3 M, inout mat3 V, int p, int q) {
  float a = dot(M[p], M[p]), b = dot(M[q], M[q]), c = dot(M[p], M[q]);
  bool rotate = c * c > (JACOBI_TOLERANCE * JACOBI_TOLERANCE) * a * b;
  bool far = c * c > JACOBI_TOLERANCE * a * b;
  // h and g scaled to at most 1 in magnitude (unlike the double twin): the columns of a rank
  // deficient M reach 1e-19, whose squares are denormal in float and would give a (cs, sn) off
  // the unit circle, so a V that is no longer a rotation.
  float h = b - a, g = 2.0 * c;
  float largest = max(abs(h), abs(g));
  float unit = 1.0 / (largest > 0.0 ? largest : 1.0);
  h *= unit;
  g *= unit;
  float root = sqrt(h * h + g * g);
  float k = abs(h) + root;
  float w = 1.0 / sqrt(rotate ? 2.0 * k * root : 1.0);
  float cs = rotate ? k * w : 1.0;
  float sn = rotate ? (h < 0.0 ? -1.0 : 1.0) * g * w : 0.0;
  vec3 mp = M[p], mq = M[q];
  M[p] = cs * mp - sn * mq;
  M[q] = sn * mp + cs * mq;
  vec3 vp = V[p], vq = V[q];
  V[p] = cs * vp - sn * vq;
  V[q] = sn * vp + cs * vq;
  return far;
}

void orthogonalise_columns(inout mat3 M, inout mat3 V) {
  for (int sweep = 0; sweep < MAX_JACOBI_SWEEPS; ++sweep) {
    bool r01 = jacobi_rotate(M, V, 0, 1);
    bool r02 = jacobi_rotate(M, V, 0, 2);
    bool r12 = jacobi_rotate(M, V, 1, 2);
    if (!(r01 || r02 || r12)) break;
  }
}

void sort_pair(inout mat3 M, inout mat3 V, int i, int j) {
  bool swap = dot(M[j], M[j]) > dot(M[i], M[i]);
  vec3 mi = M[i], mj = M[j], vi = V[i], vj = V[j];
  M[i] = swap ? mj : mi;
  M[j] = swap ? -mi : mj;
  V[i] = swap ? vj : vi;
  V[j] = swap ? -vi : vj;
}

void sort_singular_values(inout mat3 M, inout mat3 V) {
  sort_pair(M, V, 0, 1);
  sort_pair(M, V, 0, 2);
  sort_pair(M, V, 1, 2);
}

// Zeroes M(q, col) by a Givens rotation of rows p and q; U <- U G^T keeps U M fixed.
void givens_zero(inout mat3 M, inout mat3 U, int p, int q, int col) {
  float a = M[col][p], b = M[col][q];
  float largest = max(abs(a), abs(b));  // scaled as in jacobi_rotate, against denormal squares
  bool nonzero = largest > 0.0;
  a /= nonzero ? largest : 1.0;
  b /= nonzero ? largest : 1.0;
  float inverse = 1.0 / sqrt(nonzero ? a * a + b * b : 1.0);
  float c = nonzero ? a * inverse : 1.0, s = nonzero ? b * inverse : 0.0;
  for (int k = 0; k < 3; ++k) {
    float mp = M[k][p], mq = M[k][q];
    M[k][p] = c * mp + s * mq;
    M[k][q] = -s * mp + c * mq;
    float up = U[p][k], uq = U[q][k];
    U[p][k] = c * up + s * uq;
    U[q][k] = -s * up + c * uq;
  }
}

mat3 qr_givens(inout mat3 M) {
  mat3 U = mat3(1.0);
  givens_zero(M, U, 0, 1, 0);
  givens_zero(M, U, 0, 2, 0);
  givens_zero(M, U, 1, 2, 1);
  return U;
}

// A = U diag(sigma) V^T, U and V rotations, sigma sorted with only sigma.z possibly negative.
// V enters as the warm start and leaves as the V of A.
mat3 svd(mat3 A, inout mat3 V, out vec3 sigma) {
  float scale = 0.0;
  for (int c = 0; c < 3; ++c) scale = max(scale, max(abs(A[c].x), max(abs(A[c].y), abs(A[c].z))));
  float inverse = 1.0 / (scale > 0.0 ? scale : 1.0);
  mat3 M = (A * inverse) * V;
  orthogonalise_columns(M, V);
  sort_singular_values(M, V);
  mat3 U = qr_givens(M);
  sigma = vec3(M[0][0], M[1][1], M[2][2]) * scale;
  return U;
}

// Gram-Schmidt on the columns, keeping the first one's direction and the handedness.
mat3 orthonormalised(mat3 V) {
  vec3 x = normalize(V[0]);
  vec3 y = normalize(V[1] - dot(x, V[1]) * x);
  return mat3(x, y, cross(x, y));
}

mat3 closest_rotation(mat3 S, inout mat3 V) {
  vec3 sigma;
  mat3 U = svd(S, V, sigma);
  return V * transpose(U);
}
