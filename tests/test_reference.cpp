// Against the original authors' results (shared/reference): our evaluator reproduces theirs on
// their outputs, and our runs converge to energies no higher than theirs.
#include <filesystem>
#include <fstream>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "test_files.h"

using cubist::testing::read_text;
using cubist::testing::Run;
using cubist::testing::run_cubist;
using cubist::testing::TempDir;

namespace {
nlohmann::json reference_entries(const std::filesystem::path& shared) {
  std::ifstream in(shared / "reference" / "reference.json");
  REQUIRE(in);
  return nlohmann::json::parse(in);
}

std::string lambda_text(const nlohmann::json& entry) { return entry.at("lambda").dump(); }

nlohmann::json energy_of(const std::string& rest, const std::string& deformed, const std::string& lambda,
                         const std::string& frame) {
  const Run run =
      run_cubist("energy '" + rest + "' '" + deformed + "' --lambda " + lambda + " --frame " + frame);
  CAPTURE(run.output);
  REQUIRE(run.exit_code == 0);
  return nlohmann::json::parse(run.output);
}
}  // namespace

TEST_CASE("cubist energy reproduces the reference evaluation of the authors' outputs") {
  const auto shared = cubist::testing::shared_dir();
  if (shared.empty()) return;
  for (const auto& entry : reference_entries(shared)) {
    const std::string mesh = entry.at("mesh");
    CAPTURE(mesh);
    CAPTURE(lambda_text(entry));
    const nlohmann::json e =
        energy_of((shared / "meshes" / (mesh + ".obj")).string(),
                  (shared / "reference" / entry.at("output").get<std::string>()).string(), lambda_text(entry),
                  "normalized");
    const nlohmann::json& expected = entry.at("eval");
    CHECK(e["frame"] == "normalized");
    for (const char* term : {"energy", "arap", "l1"})
      CHECK(e[term].get<double>() == doctest::Approx(expected[term].get<double>()).epsilon(1e-4));
    CHECK(e["cubeness"].get<double>() == doctest::Approx(expected["cubeness"].get<double>()).epsilon(1e-4));
  }
}

TEST_CASE("stylize converges on every shared mesh to at most 1.01 times the authors' energy") {
  const auto shared = cubist::testing::shared_dir();
  if (shared.empty()) return;
  TempDir dir;
  for (const auto& entry : reference_entries(shared)) {
    const std::string mesh = entry.at("mesh");
    const std::string lambda = lambda_text(entry);
    CAPTURE(mesh);
    CAPTURE(lambda);
    const std::string rest = (shared / "meshes" / (mesh + ".obj")).string();
    const std::string out = dir.file(mesh + "_" + lambda + ".obj");
    const std::string stats = dir.file(mesh + "_" + lambda + ".json");
    const Run run = run_cubist("stylize -q '" + rest + "' -o '" + out + "' --lambda " + lambda +
                               " --stats '" + stats + "'");
    CAPTURE(run.output);
    REQUIRE(run.exit_code == 0);
    const nlohmann::json s = nlohmann::json::parse(read_text(stats));
    CHECK(s["converged"] == true);
    const auto& history = s["history"];
    REQUIRE(history.size() >= 2);
    CHECK(history.back()["energy"].get<double>() < history.front()["energy"].get<double>());
    const nlohmann::json e = energy_of(rest, out, lambda, "input");
    CHECK(e["frame"] == "input");
    const double authors = entry.at("eval").at("energy");
    MESSAGE(mesh << " lambda " << lambda << ": energy " << e["energy"].get<double>() << " vs authors "
                 << authors << ", " << s["iterations"] << " iterations vs " << entry.at("iterations"));
    CHECK(e["energy"].get<double>() <= 1.01 * authors);
  }
}
