// What the text mesh readers and writers share: tokens, lines, numbers read with the file and
// line named in every error, and numbers written exactly. Internal to the library.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "cubist/error.h"

namespace cubist {

// Splits on blanks; a view into the line, so tails can be kept verbatim.
std::vector<std::string_view> tokens_of(std::string_view line);
// The same into `tokens` (cleared first), for a reader that splits every line of a file: one
// vector for all of them instead of an allocation a line.
void split_tokens(std::string_view line, std::vector<std::string_view>& tokens);

// Throws InputError unless `path` names a regular file (a device or a pipe, a link to /dev/zero
// say, would be read until memory runs out).
void check_regular_file(const std::string& path);

// The bytes of `path`, through one descriptor that is opened without blocking (a FIFO is refused,
// never waited on) and asked whether it is a regular file of at most `max_bytes` before a byte is
// read. Throws InputError naming the path: missing, a folder, a device or pipe, too large.
std::string read_whole_file(const std::string& path,
                            std::uint64_t max_bytes = std::numeric_limits<std::uint64_t>::max());

// Lines ended by LF, CR LF or a lone CR (old Mac files), without a UTF-8 byte order mark; the
// views point into `text`.
std::vector<std::string_view> line_views(const std::string& text);
std::vector<std::string> split_lines(const std::string& text);

// Shortest text that reads back as exactly `value`.
void append_number(std::string& out, double value);

// "keyword x y z".
void append_xyz(std::string& out, const char* keyword, const Eigen::RowVector3d& p);

class TextReader {
public:
  explicit TextReader(std::string path) : path_(std::move(path)) {}
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(path_ + ":" + std::to_string(line) + ": " + message);
  }
  [[noreturn]] void fail(const std::string& message) const { throw InputError(path_ + ": " + message); }
  double number(std::string_view token, int line, const char* what) const {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    double value = 0.0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size())
      fail(line, std::string("cannot read ") + what + " '" + std::string(token) + "'");
    if (!std::isfinite(value))
      fail(line, std::string("non-finite ") + what + " '" + std::string(token) + "'");
    return value;
  }
  long integer(std::string_view token, int line, const char* what) const {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    long value = 0;
    const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (error != std::errc() || end != token.data() + token.size())
      fail(line, std::string("cannot read ") + what + " '" + std::string(token) + "'");
    return value;
  }
  const std::string& path() const { return path_; }

private:
  std::string path_;
};

}  // namespace cubist
