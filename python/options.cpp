#include "options.h"

#include <limits>

#include <string>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "arrays.h"

namespace py = pybind11;

namespace cubist::python {

namespace {

template <class Value>
Value named(const py::handle& value, const char* keyword, std::span<const Choice<Value>> choices) {
  return choice_named(choices, py::cast<std::string>(value), keyword);
}

constexpr Choice<int> kRefineNames[] = {{"auto", InputOptions::automatic_refinement}, {"off", 0}};

std::shared_ptr<const PolyhedralStyle> style_from(const py::handle& value) {
  if (py::isinstance<py::str>(value)) {
    const auto name = py::cast<std::string>(value);
    return named_style(name);
  }
  // (directions, distances): a polyhedron of one face pair per direction.
  const auto [directions, distances] =
      py::cast<std::pair<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>, std::vector<double>>>(
          value);
  std::vector<Eigen::Vector3d> d;
  for (Eigen::Index k = 0; k < directions.rows(); ++k) d.emplace_back(directions.row(k).transpose());
  return std::make_shared<const PolyhedralStyle>("custom", d, distances);
}

}  // namespace

std::vector<Eigen::Matrix3d> matrices_from(const py::object& array, const char* what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!a || a.ndim() != 3 || a.shape(1) != 3 || a.shape(2) != 3)
    throw InputError(std::string(what) + ": an N by 3 by 3 array of rotations");
  std::vector<Eigen::Matrix3d> matrices(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) matrices[i](r, c) = a.at(i, r, c);
  return matrices;
}

py::array_t<double> array_of(const std::vector<Eigen::Matrix3d>& matrices) {
  py::array_t<double> a({static_cast<py::ssize_t>(matrices.size()), py::ssize_t{3}, py::ssize_t{3}});
  auto out = a.mutable_unchecked<3>();
  for (size_t i = 0; i < matrices.size(); ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out(i, r, c) = matrices[i](r, c);
  return a;
}

namespace {

// One keyword of stylize() and Stylizer() into the options or controls.
void read_keyword(const std::string& name, const py::handle& value, StylizeOptions& options, Controls& controls,
                  Eigen::Index vertex_count) {
  constexpr long long most_int = std::numeric_limits<int>::max();
  if (name == "plain")
    return;  // read first, by options_from
  else if (name == "tolerance")
    options.tolerance = real_from(value, "tolerance");
  else if (name == "max_iterations")
    options.max_iterations = whole_from(value, "max_iterations", 0, most_int);
  else if (name == "energy_tolerance")
    options.energy_tolerance = real_from(value, "energy_tolerance");
  else if (name == "time_budget")
    options.time_budget_s = real_from(value, "time_budget");
  else if (name == "warm_start")
    options.warm_start = py::cast<bool>(value);
  else if (name == "anderson")
    options.anderson_history = whole_from(value, "anderson", 0, 32);
  else if (name == "coarse_levels")
    options.coarse_levels =
        value.is_none() ? StylizeOptions::automatic_levels : whole_from(value, "coarse_levels", 0, 8);
  else if (name == "levels")
    throw py::type_error("cubist: keyword 'levels' is now 'coarse_levels' (one name with the library and --coarse-levels)");
  else if (name == "threads")
    options.threads = whole_from(value, "threads", 0, most_int);
  else if (name == "weights")
    options.weights = named(value, "weights", weights_choices());
  else if (name == "anchor")
    options.anchor = anchor_from_string(py::cast<std::string>(value));
  else if (name == "up")
    options.up_axis = named(value, "up", up_axis_choices());
  else if (name == "style")
    options.style.polyhedron = style_from(value);
  else if (name == "axes")
    options.style.axes = py::cast<Eigen::Matrix3d>(value);
  else if (name == "axis_weights")
    options.style.weights = py::cast<Eigen::Vector3d>(value);
  else if (name == "pins")
    controls.pins = indices_from(value, "pins", vertex_count);
  else if (name == "pin_targets")
    controls.pin_targets = vertices_from(value, "pin_targets");
  else if (name == "weld")
    controls.input.weld = py::cast<bool>(value);
  else if (name == "weld_tolerance")
    controls.input.weld_fraction = real_from(value, "weld_tolerance");
  else if (name == "refine")
    controls.input.refine = py::isinstance<py::str>(value)
                                ? named(value, "refine", std::span<const Choice<int>>(kRefineNames))
                                : whole_from(value, "refine", 0, 5);
  else if (name == "orientations")
    controls.vertex_axes = matrices_from(py::reinterpret_borrow<py::object>(value), "orientations");
  else
    throw py::type_error("cubist: unknown keyword argument '" + name + "'");
}

}  // namespace

StylizeOptions options_from(const py::object& lam, const py::kwargs& keywords, Controls& controls,
                            Eigen::Index vertex_count) {
  const bool plain = keywords.contains("plain") && py::cast<bool>(keywords["plain"]);
  StylizeOptions options = plain ? StylizeOptions::plain() : StylizeOptions{};
  controls.input = plain ? InputOptions::plain() : InputOptions{};
  if (py::isinstance<py::float_>(lam) || py::isinstance<py::int_>(lam)) {
    options.lambda = real_from(lam, "lam");
  } else {
    controls.per_vertex_lambda = values_from(lam, "lam", vertex_count);
  }
  for (const auto& [key, value] : keywords) {
    const auto name = py::cast<std::string>(key);
    try {
      read_keyword(name, value, options, controls, vertex_count);
    } catch (const py::cast_error&) {  // pybind11's words ("Unable to cast Python instance ...") say less
      throw InputError(name + ": a value of the wrong type (" + py::str(py::type::of(value)).cast<std::string>() + ")");
    }
  }
  options.validate();
  controls.input.validate();
  return options;
}

VertexControls vertex_controls(const Vertices& V, const Controls& controls) {
  VertexControls out;
  out.lambda = controls.per_vertex_lambda;
  out.axes = controls.vertex_axes;
  out.pins = controls.pins;
  if (controls.pin_targets) {
    out.targets = *controls.pin_targets;
    return out;
  }
  out.targets.resize(static_cast<Eigen::Index>(controls.pins.size()), 3);
  for (size_t k = 0; k < controls.pins.size(); ++k) {
    const int i = controls.pins[k];
    if (i < 0 || i >= V.rows())
      throw InputError("pins: vertex " + std::to_string(i) + " is out of range (" + std::to_string(V.rows()) +
                       " vertices)");
    out.targets.row(static_cast<Eigen::Index>(k)) = V.row(i);
  }
  return out;
}

}  // namespace cubist::python
