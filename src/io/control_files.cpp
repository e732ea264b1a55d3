#include "cubist/control_files.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "cubist/error.h"
#include "io/text_reader.h"

namespace cubist {

namespace {

// Calls `line(tokens, where)` for each line of `path` that holds anything once its # comment is
// cut, with `where` = "path:line: " for messages.
template <class Line>
void for_each_data_line(const std::string& path, Line line) {
  const std::string file = read_whole_file(path);
  int number = 0;
  for (const std::string_view view : line_views(file)) {
    ++number;
    std::string text(view);
    if (const size_t hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    std::istringstream fields(text);
    std::vector<std::string> tokens;
    for (std::string t; fields >> t;) tokens.push_back(t);
    if (!tokens.empty()) line(tokens, path + ":" + std::to_string(number) + ": ");
  }
}

// A finite number, or an InputError at `where` naming `what` was expected.
double finite_number(const std::string& token, const std::string& where, const char* what) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size() || !std::isfinite(value))
    throw InputError(where + "cannot read " + what + " from '" + token + "'");
  return value;
}

}  // namespace

Eigen::VectorXd read_vertex_values(const std::string& path, int vertex_count) {
  std::vector<double> values;
  for_each_data_line(path, [&](const std::vector<std::string>& tokens, const std::string& where) {
    if (tokens.size() != 1) throw InputError(where + "expected one lambda per line");
    const double value = finite_number(tokens[0], where, "a lambda");
    if (value < 0.0) throw InputError(where + "lambda must be finite and >= 0, got " + tokens[0]);
    values.push_back(value);
  });
  if (static_cast<int>(values.size()) != vertex_count)
    throw InputError(path + ": " + std::to_string(values.size()) + " values for " +
                     std::to_string(vertex_count) + " vertices");
  return Eigen::Map<const Eigen::VectorXd>(values.data(), vertex_count);
}

PinList read_pins(const std::string& path, const Vertices& V) {
  PinList pins;
  std::vector<Eigen::RowVector3d> positions;
  for_each_data_line(path, [&](const std::vector<std::string>& tokens, const std::string& where) {
    if (tokens.size() != 1 && tokens.size() != 4)
      throw InputError(where + "expected 'index' or 'index x y z', got " + std::to_string(tokens.size()) +
                       " fields");
    long index = -1;
    const auto [end, error] = std::from_chars(tokens[0].data(), tokens[0].data() + tokens[0].size(), index);
    if (error != std::errc() || end != tokens[0].data() + tokens[0].size())
      throw InputError(where + "cannot read a vertex index from '" + tokens[0] + "'");
    if (index < 0 || index >= V.rows())
      throw InputError(where + "vertex " + tokens[0] + " out of range (the mesh has " +
                       std::to_string(V.rows()) + " vertices, numbered from 0)");
    Eigen::RowVector3d p = V.row(index);
    for (size_t c = 1; c < tokens.size(); ++c)
      p(static_cast<Eigen::Index>(c - 1)) = finite_number(tokens[c], where, "a finite coordinate");
    if (std::find(pins.vertices.begin(), pins.vertices.end(), static_cast<int>(index)) != pins.vertices.end())
      throw InputError(where + "vertex " + tokens[0] + " is pinned twice");
    pins.vertices.push_back(static_cast<int>(index));
    positions.push_back(p);
  });
  pins.targets.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (size_t k = 0; k < positions.size(); ++k) pins.targets.row(static_cast<Eigen::Index>(k)) = positions[k];
  return pins;
}

std::vector<Eigen::Matrix3d> read_orientations(const std::string& path, int vertex_count) {
  std::vector<Eigen::Matrix3d> axes;
  for_each_data_line(path, [&](const std::vector<std::string>& tokens, const std::string& where) {
    if (tokens.size() != 3) throw InputError(where + "expected 'RX RY RZ' in degrees");
    double angle[3];
    for (int c = 0; c < 3; ++c) angle[c] = finite_number(tokens[static_cast<size_t>(c)], where, "a finite angle");
    if (static_cast<int>(axes.size()) >= vertex_count)
      throw InputError(where + "more lines than the mesh's " + std::to_string(vertex_count) + " vertices");
    axes.push_back(euler_degrees(angle[0], angle[1], angle[2]));
  });
  if (static_cast<int>(axes.size()) != vertex_count)
    throw InputError(path + ": " + std::to_string(axes.size()) + " orientations for " +
                     std::to_string(vertex_count) + " vertices");
  return axes;
}

std::shared_ptr<const PolyhedralStyle> read_style_file(const std::string& path) {
  std::vector<Eigen::Vector3d> directions;
  std::vector<double> distances;
  std::vector<std::string> labels;
  for_each_data_line(path, [&](const std::vector<std::string>& tokens, const std::string& where) {
    if (tokens.size() != 3 && tokens.size() != 4)
      throw InputError(where + "expected 'x y z' or 'x y z distance', got " + std::to_string(tokens.size()) +
                       " fields");
    Eigen::Vector3d d;
    for (int c = 0; c < 3; ++c) d(c) = finite_number(tokens[static_cast<size_t>(c)], where, "a direction component");
    directions.push_back(d);
    distances.push_back(tokens.size() == 4 ? finite_number(tokens[3], where, "a face distance") : 1.0);
    labels.push_back(where.substr(0, where.size() - 2));  // "path:line"
  });
  try {
    return std::make_shared<PolyhedralStyle>(path, directions, distances, labels);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace cubist
