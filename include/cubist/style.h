// Polyhedral styles: the cube's L1 term generalised to another convex polyhedron P, and the
// frame and per-axis weights of the style.
//
// |y|_1 is the support function of the cube [-1,1]^3, h(y) = max over points p of P of p.y,
// and that, not the sum of |b.y| over face normals b, is what generalises: on the unit sphere
// h_P is smallest, 1 for a P whose faces touch the unit sphere, exactly at P's face normals, so
// lambda a h_P(R n) turns every normal toward a face of P. (The sum of |b_k . y| over an
// octahedron's four face-normal directions is instead smallest at the cross products b_j x b_k,
// the normals of a rhombic dodecahedron.) For the cube the two agree.
//
// P is given by face-normal directions d_k, each standing for the pair of faces +-d_k at
// distance w_k from the centre: P = { y : |d_k . y| <= w_k }. The ADMM z-step is the proximal
// operator of t h_P, which by Moreau's identity is x - proj_{tP}(x): the nearest point of the
// scaled polyhedron, found exactly from P's faces and edges (project_onto_scaled below).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cubist {

struct StylePlane {  // normal . y <= distance, |normal| = 1
  Eigen::Vector3d normal;
  double distance;
};

struct StyleEdge {  // start + s direction for s in [0, 1]
  Eigen::Vector3d start, direction;
};

class PolyhedralStyle {
public:
  // Throws InputError naming the direction that is zero, not finite, parallel to another, has a
  // distance that is not > 0, or when the directions do not span space (P would be unbounded).
  // At most 32 directions. Messages call direction k `labels[k]` ("direction k+1" by default;
  // a file reader passes "path:line").
  PolyhedralStyle(std::string name, const std::vector<Eigen::Vector3d>& directions,
                  const std::vector<double>& distances, std::vector<std::string> labels = {});

  const std::string& name() const { return name_; }
  const std::vector<Eigen::Vector3d>& directions() const { return directions_; }  // unit
  const std::vector<double>& distances() const { return distances_; }

  // P's faces (2 per direction, fewer where a pair never touches P) and, for face m, the planes
  // of its neighbours across its polygon's sides: sides()[m * max_sides() + j]. Faces with fewer
  // sides repeat their first, which leaves the test they are used in unchanged.
  const std::vector<StylePlane>& faces() const { return faces_; }
  const std::vector<StylePlane>& sides() const { return sides_; }
  int max_sides() const { return max_sides_; }
  const std::vector<StyleEdge>& edges() const { return edges_; }
  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }

  // h_P(y) = max over P's vertices of v . y.
  double support(const Eigen::Vector3d& y) const;

private:
  std::string name_;
  std::vector<Eigen::Vector3d> directions_;
  std::vector<double> distances_;
  std::vector<StylePlane> faces_, sides_;
  int max_sides_ = 0;
  std::vector<StyleEdge> edges_;
  std::vector<Eigen::Vector3d> vertices_;
};

// "octahedron" and "dodecahedron" (faces at distance 1); nullptr for "cube", which the solver
// handles in closed form. Throws InputError for other names.
std::shared_ptr<const PolyhedralStyle> named_style(const std::string& name);
bool is_named_style(const std::string& name);  // one of style_names()
// The named styles, as the command line's --style and Python's `style` spell them.
std::span<const char* const> style_names();  // cube, octahedron, dodecahedron
std::string style_name_list();                // "cube, octahedron or dodecahedron"

// The frame of the style the normals turn toward (the style term): for the cube, the paper's L1
// term lambda a |W (A^T R n)|_1 with A's columns the cube's axes
// (a rotation of the coordinate axes; the identity by default) and W a weight per axis. The
// split variable is z = A^T R n, so the R-step fits S = S_pre + rho n (A (z - u))^T and the z-step
// shrinks each component by its own weight. With A = I and W = 1 every operation reduces to
// DESIGN.md's exactly, bit for bit.
// With a polyhedral style the term is lambda a h_P(A^T R n) instead, the z-step its exact
// proximal operator, and the weights are unused (they must stay 1).
struct StyleFrame {
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d weights = Eigen::Vector3d::Ones();
  std::shared_ptr<const PolyhedralStyle> polyhedron;  // null: the cube, in closed form
};

// The style's axes turned by Euler angles in degrees, R = Rz Ry Rx (`cubist stylize
// --orientation RX RY RZ`, Blender's XYZ Euler): the one definition the command line, Python and
// the batch runner use, so that their results agree bit for bit.
Eigen::Matrix3d euler_degrees(double rx, double ry, double rz);

}  // namespace cubist
