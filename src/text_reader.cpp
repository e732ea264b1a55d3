#include "text_reader.h"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cubist {

std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

void check_regular_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory");
  // A device or a pipe (a link to /dev/zero, say) would be read until memory runs out.
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file");
}

std::string read_whole_file(const std::string& path) {
  check_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading");
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return contents.str();
}

std::vector<std::string_view> line_views(const std::string& text) {
  std::vector<std::string_view> lines;
  size_t start = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  while (start < text.size()) {
    size_t end = text.find_first_of("\r\n", start);
    if (end == std::string::npos) end = text.size();
    lines.push_back(std::string_view(text).substr(start, end - start));
    start = end + (text.compare(end, 2, "\r\n") == 0 ? 2 : 1);
  }
  return lines;
}

std::vector<std::string> split_lines(const std::string& text) {
  const std::vector<std::string_view> views = line_views(text);
  return std::vector<std::string>(views.begin(), views.end());
}

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest exact
  out.append(buffer, result.ptr);
}

void append_xyz(std::string& out, const char* keyword, const Eigen::RowVector3d& p) {
  out += keyword;
  for (int c = 0; c < 3; ++c) {
    out += ' ';
    append_number(out, p(c));
  }
}

}  // namespace cubist
