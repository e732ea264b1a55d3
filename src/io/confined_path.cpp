#include "io/confined_path.h"

#include <algorithm>
#include <cctype>

namespace cubist {

std::string outside_folder_reason(std::string_view name) {
  const size_t colon = name.find(':');
  if (colon != std::string_view::npos && colon > 0 &&
      std::all_of(name.begin(), name.begin() + static_cast<std::ptrdiff_t>(colon), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.';
      }))
    return "has a scheme (" + std::string(name.substr(0, colon)) + ":); only relative paths are read";
  if (name.find('\0') != std::string_view::npos) return "holds a NUL byte";
  if (name.empty()) return "is empty";
  if (name.front() == '/' || name.front() == '\\') return "is an absolute path";
  int depth = 0;  // folders below the naming file's, walking the name's parts
  for (size_t start = 0; start <= name.size();) {
    size_t end = name.find_first_of("/\\", start);
    if (end == std::string_view::npos) end = name.size();
    const std::string_view part = name.substr(start, end - start);
    if (part == "..") {
      if (--depth < 0) return kClimbsOutOfFolder;
    } else if (!part.empty() && part != ".") {
      ++depth;
    }
    start = end + 1;
  }
  return {};
}

bool resolves_inside(const std::filesystem::path& file, const std::filesystem::path& folder) {
  std::error_code error;
  const std::filesystem::path real = std::filesystem::canonical(file, error);
  if (error) return false;
  const std::filesystem::path real_folder = std::filesystem::canonical(folder.empty() ? "." : folder, error);
  if (error) return false;
  const auto [folder_end, file_at] = std::mismatch(real_folder.begin(), real_folder.end(), real.begin(), real.end());
  return folder_end == real_folder.end() && file_at != real.end();
}

}  // namespace cubist
