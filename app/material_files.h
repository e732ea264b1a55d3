// An OBJ written into another folder names its material libraries (`mtllib`) relative to
// itself: they are copied next to it, with the texture paths inside rewritten to still reach the
// textures, so the result opens with its materials.
#pragma once

#include <string>
#include <vector>

#include "cubist/mesh_io.h"

namespace cubist::cli {

// Copies the .mtl files that `source` (an OBJ) names into `output`'s folder where that is not
// the source's and no file of the name is there yet. Returns one line per library for the user
// (copied, or why not); nothing when there is nothing to do.
std::vector<std::string> carry_material_libraries(const MeshFile& source, const std::string& output);

}  // namespace cubist::cli
