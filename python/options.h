// Python keyword arguments to StylizeOptions and the controls of a Stylizer.
#pragma once

#include <optional>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cubist/cubist.h>

namespace cubist::python {

// What a Stylizer is given beyond its options: a per-vertex lambda, pins, orientations, and
// what the input pipeline does before the solve (weld, refine).
struct Controls {
  std::optional<Eigen::VectorXd> per_vertex_lambda;
  std::vector<int> pins;
  std::optional<Vertices> pin_targets;  // default: the pinned vertices' rest positions
  std::vector<Eigen::Matrix3d> vertex_axes;
  InputOptions input;
};

// `lam` (a number, or one value per vertex) and the keywords of stylize() and Stylizer(); raises
// TypeError naming a keyword it does not know and ValueError (cubist.InputError) for a bad value.
// `vertex_count` sizes a per-vertex `lam` and bounds the pins.
StylizeOptions options_from(const pybind11::object& lam, const pybind11::kwargs& keywords,
                            Controls& controls, Eigen::Index vertex_count);

// The controls per input vertex, as the library's pipeline takes them (pin targets default to
// the rest positions of V).
VertexControls vertex_controls(const Vertices& V, const Controls& controls);

// N by 3 by 3 arrays of rotations, both ways.
std::vector<Eigen::Matrix3d> matrices_from(const pybind11::object& array, const char* what);
pybind11::array_t<double> array_of(const std::vector<Eigen::Matrix3d>& matrices);

}  // namespace cubist::python
