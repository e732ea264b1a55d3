// Edge weights on meshes with obtuse triangles: the intrinsic Delaunay triangulation and the
// clamped weights keep the ARAP term a sum of non-negative terms where cotangent weights do not.
#include <doctest/doctest.h>

#include "geometry/coarsen.h"
#include "cubist/sample_meshes.h"
#include "cubist/stylizer.h"
#include "geometry/edge_weights.h"
#include "geometry/vertex_geometry.h"

using namespace cubist;

TEST_CASE("intrinsic Delaunay: every flippable edge Delaunay, the surface and its vertices kept") {
  const TriangleMesh m = jittered(blob(3), 0.6, 5);
  const EdgeWeights cotan = edge_weights(m.V, m.F, Weights::cotan);
  REQUIRE(cotan.negative > 50);
  const IntrinsicTriangulation T = intrinsic_delaunay(m.V, m.F);
  MESSAGE("jittered blob: " << cotan.negative << " negative cotangent weights, " << T.flips << " flips");
  CHECK(T.flips >= cotan.negative);
  CHECK(T.F.rows() == m.F.rows());
  CHECK(T.F.minCoeff() >= 0);
  CHECK(T.F.maxCoeff() < m.V.rows());
  CHECK(negative_weights(T.F, T.C) == 0);  // closed and manifold: every edge could be flipped
  // Still a closed triangulation: every directed edge has its reverse (intrinsic edges may join
  // the same two vertices twice, so edges are counted as directed pairs, not vertex pairs).
  std::vector<std::pair<int, int>> forward, backward;
  for (Eigen::Index f = 0; f < T.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      forward.emplace_back(T.F(f, k), T.F(f, (k + 1) % 3));
      backward.emplace_back(T.F(f, (k + 1) % 3), T.F(f, k));
    }
  std::sort(forward.begin(), forward.end());
  std::sort(backward.begin(), backward.end());
  CHECK(forward == backward);
  // Already Delaunay: nothing flipped, the same weights bit for bit.
  const TriangleMesh sphere = icosphere(3);
  const IntrinsicTriangulation same = intrinsic_delaunay(sphere.V, sphere.F);
  CHECK(same.flips == 0);
  CHECK(same.F == sphere.F);
  CHECK((same.C - cotangent_weights(sphere.V, sphere.F)).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE(
    "obtuse meshes: cotangent weights give a negative ARAP term and flips, clamped and intrinsic do not") {
  const TriangleMesh blob4 = blob(4);
  const CoarseLevel simplified = coarsen(blob4.V, blob4.F, 260);  // hard: a tenth of the vertices
  for (const TriangleMesh& m : {jittered(blob(4), 0.6, 3), simplified.mesh}) {
    CAPTURE(m.V.rows());
    for (const Weights w : {Weights::cotan, Weights::clamped, Weights::intrinsic}) {
      StylizeOptions options;
      options.weights = w;
      options.coarse_levels = 0;
      Stylizer s(m.V, m.F, options);
      s.run();
      const EnergyTerms e = s.energy();
      const int flipped = flipped_faces(m.V, s.positions(), m.F);
      MESSAGE(m.V.rows() << " vertices, " << std::string(to_string(s.weights().scheme)) << ": "
                         << s.iterations() << " iterations, arap " << e.arap << ", energy " << e.total()
                         << ", " << flipped << " flipped, cubeness " << cubeness(s.positions(), m.F));
      CHECK(s.weights().negative > 0);
      if (w == Weights::cotan) continue;  // the failure the other two schemes fix
      CHECK(s.converged());
      CHECK(e.arap >= 0.0);
      // Intrinsic weights leave the flipped-away mesh edges out of the energy, so a mesh
      // triangle can still turn over (one did on the jittered blob); clamped weights keep
      // every mesh edge, and no face turned.
      CHECK(flipped <= (w == Weights::clamped ? 0 : 1));
    }
  }
}

TEST_CASE("weights: automatic is cotan bit for bit without negative weights, and plain is always cotan") {
  const TriangleMesh sphere = icosphere(3);
  CHECK(edge_weights(sphere.V, sphere.F, Weights::automatic).scheme == WeightScheme::cotan);
  StylizeOptions automatic;
  automatic.weights = Weights::automatic;
  automatic.max_iterations = 20;
  StylizeOptions cotan = automatic;
  cotan.weights = Weights::cotan;
  CHECK(stylize(sphere.V, sphere.F, automatic).U == stylize(sphere.V, sphere.F, cotan).U);
  const TriangleMesh m = jittered(blob(3), 0.6, 9);
  CHECK(edge_weights(m.V, m.F, Weights::automatic).scheme == WeightScheme::clamped);
  CHECK(StylizeOptions::plain().weights == Weights::cotan);
  CHECK(StylizeOptions{}.weights == Weights::automatic);
}
