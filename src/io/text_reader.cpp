#include "io/text_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <new>

namespace cubist {

std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> tokens;
  split_tokens(line, tokens);
  return tokens;
}

void split_tokens(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
}

void check_regular_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory");
  // A device or a pipe (a link to /dev/zero, say) would be read until memory runs out.
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file");
}

std::string read_whole_file(const std::string& path, std::uint64_t max_bytes) {
  // Non-blocking, so that opening a FIFO returns at once instead of waiting for a writer; what
  // the descriptor is, is then asked of the descriptor itself, so nothing can be swapped in
  // between the check and the read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int error = errno;
    if (error == ENOENT) throw InputError(path + ": no such file");
    throw InputError(path + ": cannot open for reading: " + std::strerror(error));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat status {};
  if (::fstat(fd, &status) != 0) throw InputError(path + ": cannot read: " + std::strerror(errno));
  if (S_ISDIR(status.st_mode)) throw InputError(path + ": is a directory");
  if (!S_ISREG(status.st_mode)) throw InputError(path + ": not a regular file (a device, a pipe or a socket)");
  const auto size = static_cast<std::uint64_t>(status.st_size);
  if (size > max_bytes)
    throw InputError(path + ": is " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(max_bytes) + " it may hold here");
  std::string bytes;
  try {
    bytes.resize(static_cast<size_t>(size));
  } catch (const std::bad_alloc&) {
    throw InputError(path + ": out of memory while reading its " + std::to_string(size) + " bytes");
  }
  size_t done = 0;
  while (done < bytes.size()) {  // a file that shrinks meanwhile ends early; one that grows is cut
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path + ": read error: " + std::strerror(errno));
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

std::vector<std::string_view> line_views(const std::string& text) {
  std::vector<std::string_view> lines;
  const char* const bytes = text.data();
  const size_t size = text.size();
  size_t start = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  // A line ends at its first CR or LF. Two memchr scans of the line, one for each: find_first_of
  // with a set of two looked each byte up in the set with a call of its own (a third of the time
  // an OBJ of 128 MB took to read).
  while (start < size) {
    const void* feed = std::memchr(bytes + start, '\n', size - start);
    const size_t limit = feed ? static_cast<size_t>(static_cast<const char*>(feed) - bytes) : size;
    const void* carriage = std::memchr(bytes + start, '\r', limit - start);
    const size_t end = carriage ? static_cast<size_t>(static_cast<const char*>(carriage) - bytes) : limit;
    lines.emplace_back(bytes + start, end - start);
    start = end + (end + 1 < size && bytes[end] == '\r' && bytes[end + 1] == '\n' ? 2 : 1);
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
