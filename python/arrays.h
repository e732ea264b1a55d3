// Python values to the library's types, checked as the command line checks its inputs: a wrong
// shape, kind or range is a cubist.InputError (a ValueError) with a short message naming the
// argument, never pybind11's "Unable to cast" or a dump of the array, and never a silent
// truncation (0.5 as an index) or wrap-around (an int64 index + 2^32).
#pragma once

#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cubist/cubist.h>

namespace cubist::python {

// An N x 3 array of finite real numbers.
Vertices vertices_from(const pybind11::handle& value, const char* what);

// An M x 3 array of whole numbers, each a vertex of the `vertex_count` there are (integers of
// any width, or floats that are exactly whole).
Faces faces_from(const pybind11::handle& value, const char* what, Eigen::Index vertex_count);

// A 1-D list of whole numbers, each a vertex of the `vertex_count` there are.
std::vector<int> indices_from(const pybind11::handle& value, const char* what, Eigen::Index vertex_count);

// One finite real per entry of a 1-D array of `count` entries.
Eigen::VectorXd values_from(const pybind11::handle& value, const char* what, Eigen::Index count);

// A Python int in [lowest, highest]; a bool or a float is refused.
int whole_from(const pybind11::handle& value, const char* what, long long lowest, long long highest);

// A real number (an int or a float, not a bool).
double real_from(const pybind11::handle& value, const char* what);

// A str or an os.PathLike (pathlib.Path) as a file path.
std::string path_from(const pybind11::handle& value, const char* what);

}  // namespace cubist::python
