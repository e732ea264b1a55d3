// `cubist bench --weights-study`: the edge weight schemes against each other on the shared
// meshes as they are, simplified hard and jittered (the meshes scans and decimation make).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace cubist::cli {

void run_weights_study(const std::filesystem::path& shared, const std::vector<std::string>& names);

}  // namespace cubist::cli
