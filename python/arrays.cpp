#include "arrays.h"

#include <cmath>
#include <limits>
#include <vector>

namespace py = pybind11;

namespace cubist::python {

namespace {

[[noreturn]] void refuse(const char* what, const std::string& why) { throw InputError(std::string(what) + ": " + why); }

// The value as a numpy array (a list, a tuple, an array), refusing what numpy makes an object
// or string array of.
py::array as_array(const py::handle& value, const char* what) {
  py::array array;
  try {
    array = py::array::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!array) refuse(what, std::string("expected an array, got ") + py::str(py::type::of(value)).cast<std::string>());
  return array;
}

char kind_of(const py::array& array) { return array.dtype().kind(); }

std::string shape_text(const py::array& array) {
  std::string text = "(";
  // Appended piece by piece: GCC 12's LTO warns falsely (-Wstringop-overflow) on a + chain here.
  for (py::ssize_t d = 0; d < array.ndim(); ++d) text.append(d ? ", " : "").append(std::to_string(array.shape(d)));
  return text.append(array.ndim() == 1 ? ",)" : ")");
}

void require_n_by_3(const py::array& array, const char* what) {
  if (array.ndim() != 2 || array.shape(1) != 3) refuse(what, "expected an N x 3 array, got shape " + shape_text(array));
}

}  // namespace

Vertices vertices_from(const py::handle& value, const char* what) {
  const py::array array = as_array(value, what);
  const char kind = kind_of(array);
  if (kind != 'f' && kind != 'i' && kind != 'u')
    refuse(what, std::string("expected real numbers, got an array of kind '") + kind + "'" +
                     (kind == 'c' ? " (complex)" : ""));
  require_n_by_3(array, what);
  const auto real = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  Vertices V(array.shape(0), 3);
  const auto in = real.unchecked<2>();
  for (py::ssize_t i = 0; i < in.shape(0); ++i)
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(in(i, c))) refuse(what, "row " + std::to_string(i) + " is not finite");
      V(i, c) = in(i, c);
    }
  return V;
}

namespace {

// The entries of `array` (any shape, in C order) as vertex indices, each checked while still
// wide (exact for every float and 64-bit integer) before it is narrowed to an int. `item`
// names an entry's place in messages ("face", "pin").
std::vector<int> indices_of(const py::array& array, const char* what, const char* item, py::ssize_t per_item,
                            Eigen::Index vertex_count) {
  const char kind = kind_of(array);
  if (kind != 'i' && kind != 'u' && kind != 'f')
    refuse(what, std::string("expected vertex indices (integers), got an array of kind '") + kind + "'");
  std::vector<int> out(static_cast<size_t>(array.size()));
  const auto check = [&](long double index, size_t k) {
    if (!(index >= 0 && index < static_cast<long double>(vertex_count))) {
      const std::string named = std::isfinite(static_cast<double>(index))
                                    ? std::to_string(static_cast<long long>(std::floor(index)))
                                    : std::string("a non-finite value");
      refuse(what, std::string(item) + " " + std::to_string(k / static_cast<size_t>(per_item)) + " names vertex " +
                       named + ", not one of the " + std::to_string(vertex_count) + " vertices");
    }
    out[k] = static_cast<int>(index);
  };
  if (kind == 'f') {
    const auto real = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
    for (size_t k = 0; k < out.size(); ++k) {
      const double index = real.data()[k];
      if (std::isfinite(index) && index != std::floor(index))
        refuse(what, std::string(item) + " " + std::to_string(k / static_cast<size_t>(per_item)) +
                         " has an index that is not whole (" + std::to_string(index) + ")");
      check(index, k);
    }
  } else if (kind == 'u') {
    const auto wide = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(array);
    for (size_t k = 0; k < out.size(); ++k) check(static_cast<long double>(wide.data()[k]), k);
  } else {
    const auto wide = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(array);
    for (size_t k = 0; k < out.size(); ++k) check(static_cast<long double>(wide.data()[k]), k);
  }
  return out;
}

}  // namespace

Faces faces_from(const py::handle& value, const char* what, Eigen::Index vertex_count) {
  const py::array array = as_array(value, what);
  require_n_by_3(array, what);
  const std::vector<int> corners = indices_of(array, what, "face", 3, vertex_count);
  return Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(corners.data(), array.shape(0), 3);
}

std::vector<int> indices_from(const py::handle& value, const char* what, Eigen::Index vertex_count) {
  const py::array array = as_array(value, what);
  if (array.ndim() != 1) refuse(what, "expected a list of vertex indices, got shape " + shape_text(array));
  return indices_of(array, what, "entry", 1, vertex_count);
}

Eigen::VectorXd values_from(const py::handle& value, const char* what, Eigen::Index count) {
  const py::array array = as_array(value, what);
  const char kind = kind_of(array);
  if (kind != 'f' && kind != 'i' && kind != 'u') refuse(what, std::string("expected real numbers, got kind '") + kind + "'");
  if (array.ndim() != 1 || array.shape(0) != count)
    refuse(what, "expected one value per vertex (" + std::to_string(count) + "), got shape " + shape_text(array));
  const auto real = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  Eigen::VectorXd out(count);
  for (Eigen::Index i = 0; i < count; ++i) out(i) = real.at(i);
  return out;
}

int whole_from(const py::handle& value, const char* what, long long lowest, long long highest) {
  if (!py::isinstance<py::int_>(value) || py::isinstance<py::bool_>(value))
    refuse(what, "expected a whole number, got " + py::str(py::type::of(value)).cast<std::string>());
  long long number = 0;
  try {
    number = value.cast<long long>();
  } catch (const py::cast_error&) {
    refuse(what, "must be " + std::to_string(lowest) + " .. " + std::to_string(highest));
  }
  if (number < lowest || number > highest)
    refuse(what, "must be " + std::to_string(lowest) + " .. " + std::to_string(highest) + ", got " + std::to_string(number));
  return static_cast<int>(number);
}

double real_from(const py::handle& value, const char* what) {
  if (py::isinstance<py::bool_>(value) || !(py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)))
    refuse(what, "expected a number, got " + py::str(py::type::of(value)).cast<std::string>());
  return value.cast<double>();
}

std::string path_from(const py::handle& value, const char* what) {
  try {
    const py::object path = py::module_::import("os").attr("fspath")(value);
    if (py::isinstance<py::str>(path)) return path.cast<std::string>();
  } catch (const py::error_already_set&) {
  }
  refuse(what, "expected a path (str or os.PathLike), got " + py::str(py::type::of(value)).cast<std::string>());
}

}  // namespace cubist::python
