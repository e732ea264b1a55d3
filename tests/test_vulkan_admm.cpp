// The GLSL ADMM (shaders/admm.glsl, through shaders/admm_test.comp) against src/solver/admm.h on single
// vertices chosen to be hard: flat and degenerate neighbourhoods, normals on an axis and on a
// diagonal, style weights from nothing to overwhelming, warm starts far from the start, tiny
// per-area constants, rotated axes, weighted axes and both polyhedral styles. The CPU solves the
// same problem as the GPU (inputs rounded to float first), in double.
#include <random>
#include <span>

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include "solver/admm.h"
#include "admm_test.spv.h"
#include "cubist/style.h"
#include "gpu_layout.h"
#include "vulkan_buffer.h"
#include "vulkan_device.h"
#include "vulkan_kernel.h"

using namespace cubist;

namespace {

struct Case {
  Eigen::Matrix3d S;
  Eigen::Vector3d n;
  double style_weight;
  AdmmState start;
  double scale = 1.0;  // the vertex's factor on eps_abs and rho_max
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  bool unique = true;  // the minimiser is one rotation (S not degenerate)
};

struct Fit {
  Eigen::Matrix3d R;
  AdmmState state;
  int iterations;
  bool converged;
};

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> gauss;
  return Eigen::Quaterniond(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized().toRotationMatrix();
}

// To float and back: the problem as the GPU receives it.
template <class Derived>
typename Derived::PlainObject rounded(const Eigen::MatrixBase<Derived>& M) {
  return M.template cast<float>().template cast<double>();
}

std::vector<Case> hard_cases() {
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  auto unit = [&] { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized(); };
  // S_pre of a neighbourhood with these principal second moments, deformed by a rotation.
  auto covariance = [&](double s0, double s1, double s2) {
    const Eigen::Matrix3d B = random_rotation(rng);
    return Eigen::Matrix3d(B * Eigen::Vector3d(s0, s1, s2).asDiagonal() * B.transpose() *
                           random_rotation(rng).transpose());
  };
  std::vector<Case> cases;
  auto add = [&](const Eigen::Matrix3d& S, const Eigen::Vector3d& n, double weight, bool unique = true) {
    Case c{rounded(S), rounded(n), weight, {}, 1.0, Eigen::Matrix3d::Identity(), unique};
    c.start = initial_admm_state(c.n, AdmmParameters{});
    cases.push_back(c);
  };
  const Eigen::Vector3d diagonal = Eigen::Vector3d::Ones().normalized();
  for (int k = 0; k < 8; ++k) {
    for (const double weight : {0.0, 0.02, 0.2, 1.0, 30.0}) {
      add(covariance(1.0, 0.8, 0.5), unit(), weight);                    // a typical vertex
      add(covariance(1.0, 0.6, 0.0), unit(), weight);                    // flat: every edge in one plane
      add(covariance(1.0, 0.5, 0.2), diagonal, weight);                  // the normal farthest from an axis
      add(covariance(1.0, 0.7, 0.3), Eigen::Vector3d::UnitY(), weight);  // already on an axis
    }
    add(covariance(1.0, 0.0, 0.0), unit(), 0.2, false);            // a line of edges: R is not unique
    add(Eigen::Matrix3d::Zero(), unit(), 0.2, false);              // no edges at all
    add(covariance(1.0, 0.7, 0.4), Eigen::Vector3d::Zero(), 0.2);  // no normal: pure ARAP
  }
  const size_t plain = cases.size();
  for (size_t k = 0; k < plain; k += 3) {
    Case c = cases[k];  // warm started far from z = n: rho raised, u and the basis off
    c.start.rho = 0.5;
    c.start.u = rounded(0.3 * unit());
    c.start.z = rounded(c.start.z + 0.2 * unit());
    c.start.basis = rounded(random_rotation(rng));
    cases.push_back(c);
    c = cases[k];  // a vertex of area 1e-4: its terms and constants scale with it
    c.S = rounded(1e-4 * c.S);
    c.style_weight *= 1e-4;
    c.scale = 1e-4;
    c.start = initial_admm_state(c.n, AdmmParameters{}, c.scale);
    cases.push_back(c);
    c = cases[k];  // local orientation: its own axes
    c.axes = rounded(random_rotation(rng));
    c.start = initial_admm_state(c.axes.transpose() * c.n, AdmmParameters{});
    cases.push_back(c);
  }
  return cases;
}

AdmmParameters scaled(AdmmParameters p, double scale) {
  p.eps_abs *= scale;
  p.rho_growth *= scale;
  return p;
}

Fit cpu_fit(const Case& c, const AdmmParameters& p, const StyleFrame& style) {
  AdmmState state = c.start;
  AdmmOutcome outcome;
  const StyleFrame local{c.axes, style.weights, style.polyhedron};
  const Eigen::Matrix3d R =
      fit_rotation_admm(c.S, c.n, c.style_weight, state, scaled(p, c.scale), outcome, local);
  return {R, state, outcome.iterations, outcome.converged};
}

std::vector<Fit> gpu_fits(const vk::Context& context, const std::vector<Case>& cases, const AdmmParameters& p,
                          const StyleFrame& style) {
  std::vector<gpu::vec4> input;
  for (const Case& c : cases) {
    for (int r = 0; r < 3; ++r) input.push_back(vk::to_vec4(c.S.row(r).transpose()));
    input.push_back(vk::to_vec4(c.n, c.style_weight));
    const gpu::AdmmState s = vk::to_gpu(c.start, c.scale);
    for (const gpu::vec4& v : {s.z_rho, s.u, s.basis0, s.basis1, s.basis2}) input.push_back(v);
    for (int r = 0; r < 3; ++r) input.push_back(vk::to_vec4(c.axes.row(r).transpose()));
  }
  const std::vector<gpu::vec4> style_rows = vk::style_rows(style.polyhedron.get());
  vk::Buffer in(context, input.size() * sizeof(gpu::vec4), vk::MemoryUse::device);
  vk::Buffer out(context, 9 * cases.size() * sizeof(gpu::vec4), vk::MemoryUse::device);
  vk::Buffer polyhedron(context, style_rows.size() * sizeof(gpu::vec4), vk::MemoryUse::device);
  vk::write_buffer(context, in, input.data(), input.size() * sizeof(gpu::vec4));
  vk::write_buffer(context, polyhedron, style_rows.data(), style_rows.size() * sizeof(gpu::vec4));
  vk::BufferSet set(context, 3);
  set.bind(0, in);
  set.bind(1, out);
  set.bind(2, polyhedron);
  const gpu::LocalStepPush push = vk::admm_push(p, style, cases.size());
  const vk::Kernel kernel(context, std::span<const uint32_t>(admm_test_spirv), set, sizeof(push));
  const uint32_t groups =
      static_cast<uint32_t>((cases.size() + gpu::kWorkgroupSize - 1) / gpu::kWorkgroupSize);
  vk::run_once(context, [&](VkCommandBuffer commands) { kernel.record(commands, set, &push, groups); });
  std::vector<gpu::vec4> result(9 * cases.size());
  vk::read_buffer(context, out, result.data(), result.size() * sizeof(gpu::vec4));
  auto rows = [&](size_t base) {
    Eigen::Matrix3d M;
    for (int r = 0; r < 3; ++r) M.row(r) << result[base + r].x, result[base + r].y, result[base + r].z;
    return M;
  };
  std::vector<Fit> fits;
  for (size_t k = 0; k < cases.size(); ++k) {
    const size_t base = 9 * k;
    gpu::AdmmState s{result[base + 3], result[base + 4], result[base + 5], result[base + 6],
                     result[base + 7]};
    const gpu::vec4 outcome = result[base + 8];
    fits.push_back({rows(base), vk::from_gpu(s), static_cast<int>(outcome.x), outcome.y != 0.0f});
  }
  return fits;
}

// The problem ADMM minimises over rotations: -tr(R S) + lambda a h(A^T R n).
double objective(const Case& c, const Eigen::Matrix3d& R, const StyleFrame& style) {
  const Eigen::Vector3d y = c.axes.transpose() * (R * c.n);
  const double h = style.polyhedron ? style.polyhedron->support(y) : style.weights.dot(y.cwiseAbs());
  return -(R * c.S).trace() + c.style_weight * h;
}

// How far a matrix is from a rotation. The float path's warm-start basis rounds off orthogonality
// a little at every Jacobi rotation: by about 1e-5 over the iteration cap of one local step
// (admm.glsl makes it orthonormal again at the next).
double off_rotation(const Eigen::Matrix3d& R) {
  return std::max((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
                  std::abs(R.determinant() - 1.0));
}
constexpr double rotation_tolerance = 4e-5;

// Past a style weight of a few times |S| the problem has many minima and ADMM wanders among them
// until the cap, where float and double part ways: there only a rotation is asked for. Elsewhere
// nearly every vertex must end where the CPU does, in the same iterations; a few, whose path
// passes near a fork between two minima, may end in the other one.
void check_agreement(const vk::Context& context, const StyleFrame& style) {
  const std::vector<Case> cases = hard_cases();
  AdmmParameters p;
  const std::vector<Fit> gpu = gpu_fits(context, cases, p, style);
  int compared = 0, same = 0, other_minimum = 0;
  for (size_t k = 0; k < cases.size(); ++k) {
    CAPTURE(k);
    const Case& c = cases[k];
    const Fit cpu = cpu_fit(c, p, style);
    const Fit& g = gpu[k];
    CHECK(off_rotation(g.R) < rotation_tolerance);
    const double size = c.S.norm() + c.style_weight;
    if (c.style_weight > 5.0 * c.S.norm()) continue;
    ++compared;
    const double gap = std::abs(objective(c, g.R, style) - objective(c, cpu.R, style));
    same += gap <= 1e-5 * size && std::abs(g.iterations - cpu.iterations) <= 2 &&
            g.converged == cpu.converged && (!c.unique || (g.R - cpu.R).cwiseAbs().maxCoeff() < 1e-4);
    other_minimum += gap > 2e-3 * size;
  }
  MESSAGE(same << " of " << compared << " vertices end where the CPU does; " << other_minimum
               << " in another minimum");
  CHECK(same >= 0.95 * compared);
  CHECK(other_minimum <= compared / 100);
  // One iteration from the same start: the same step, not only the same end.
  p.max_iterations = 1;
  const std::vector<Fit> first = gpu_fits(context, cases, p, style);
  for (size_t k = 0; k < cases.size(); ++k) {
    CAPTURE(k);
    const Case& c = cases[k];
    if (!c.unique) continue;
    const Fit cpu = cpu_fit(c, p, style);
    CHECK(first[k].state.rho == doctest::Approx(cpu.state.rho).epsilon(1e-6));
    const double z_size = 1.0 + cpu.state.z.norm();
    CHECK((first[k].state.z - cpu.state.z).norm() < 1e-3 * z_size);
    CHECK((first[k].state.u - cpu.state.u).norm() < 1e-3 * z_size);
  }
}

}  // namespace

TEST_CASE("the GLSL ADMM agrees with src/solver/admm.h on hard single vertices: the cube") {
  const auto context = testing::device();
  if (!context) return;
  check_agreement(*context, StyleFrame{});
}

TEST_CASE("the GLSL ADMM agrees with src/solver/admm.h: weighted axes") {
  const auto context = testing::device();
  if (!context) return;
  check_agreement(*context, StyleFrame{Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.0, 2.0, 0.5), nullptr});
}

TEST_CASE("the GLSL ADMM agrees with src/solver/admm.h: polyhedral styles") {
  const auto context = testing::device();
  if (!context) return;
  for (const char* name : {"octahedron", "dodecahedron"}) {
    CAPTURE(name);
    check_agreement(*context,
                    StyleFrame{Eigen::Matrix3d::Identity(), Eigen::Vector3d::Ones(), named_style(name)});
  }
}

TEST_CASE("the GLSL ADMM's warm start stays a rotation over many local steps") {
  const auto context = testing::device();
  if (!context) return;
  std::vector<Case> cases = hard_cases();
  const AdmmParameters p;
  double worst = 0.0;
  for (int step = 0; step < 30; ++step) {  // each run starts where the last one stopped
    const std::vector<Fit> fits = gpu_fits(*context, cases, p, StyleFrame{});
    for (size_t k = 0; k < cases.size(); ++k) {
      worst = std::max({worst, off_rotation(fits[k].R), off_rotation(fits[k].state.basis)});
      cases[k].start = fits[k].state;
    }
  }
  MESSAGE("after 30 local steps, R and the basis are within " << worst << " of rotations");
  CHECK(worst < rotation_tolerance);
}
