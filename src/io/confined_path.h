// Names that a file gives for other files (a glTF's buffer URIs, an OBJ's mtllib) are trusted
// no further than the file's own folder. Internal to the library.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace cubist {

inline constexpr const char* kClimbsOutOfFolder = "leads out of its folder";

// Why `name` cannot be a file inside the naming file's folder, judged by its text, or empty when
// it can: it must be relative (no root, no scheme such as file:), hold no NUL, and its `..` may
// not climb above the folder (kClimbsOutOfFolder). Symbolic links need the file itself:
// resolves_inside.
std::string outside_folder_reason(std::string_view name);

// Whether `file` lies inside `folder` once every symbolic link on the way is followed; false for
// a file that does not exist.
bool resolves_inside(const std::filesystem::path& file, const std::filesystem::path& folder);

}  // namespace cubist
