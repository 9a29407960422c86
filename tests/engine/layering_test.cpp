// The folders are layers (docs/architecture.md): a folder includes only itself and the folders
// below it. This test reads every source file and fails on an #include that goes upwards.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {

const std::map<std::string, std::set<std::string>> kMayInclude = {
    {"runtime", {"runtime"}},
    {"stdlib", {"stdlib", "runtime"}},
    {"inference", {"inference", "runtime"}},
    {"engine", {"engine", "inference", "stdlib", "runtime"}},
    {"lang", {"lang", "engine", "runtime"}},
    {"report", {"report", "engine", "inference", "stdlib", "runtime"}},
};

}  // namespace

TEST_CASE("layering: no folder includes a folder above it", "[layering]") {
  const std::filesystem::path root = PPI_SOURCE_DIR;
  const std::regex include(R"(^\s*#\s*include\s*"([a-z_]+)/)");
  int files = 0;
  for (const auto& [folder, allowed] : kMayInclude) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root / folder)) {
      const auto ext = entry.path().extension();
      if (ext != ".hpp" && ext != ".cpp") continue;
      ++files;
      std::ifstream in(entry.path());
      std::string line;
      int number = 0;
      while (std::getline(in, line)) {
        ++number;
        std::smatch m;
        if (!std::regex_search(line, m, include)) continue;
        const std::string target = m[1];
        if (!kMayInclude.count(target)) continue;  // not a layer (e.g. a third-party path)
        INFO(std::filesystem::relative(entry.path(), root).string() << ":" << number << ": " << line);
        CHECK(allowed.count(target) == 1);
      }
    }
  }
  CHECK(files > 50);
}

TEST_CASE("layering: the spec front end's headers reach no sampler or planner header, even through engine's", "[layering]") {
  // lang/ checks and lowers specs against the registry; what the entries' factories make (samplers,
  // planners, problems) is declared there, not included, so a change to a sampler does not
  // recompile the front end.
  const std::filesystem::path root = PPI_SOURCE_DIR;
  const std::regex include(R"re(^\s*#\s*include\s*"([a-z_]+/[^"]+)")re");
  std::set<std::string> seen;
  std::vector<std::string> todo;
  for (const auto& entry : std::filesystem::directory_iterator(root / "lang"))
    if (entry.path().extension() == ".hpp") todo.push_back("lang/" + entry.path().filename().string());
  std::map<std::string, std::string> reached_from;
  while (!todo.empty()) {
    const std::string file = todo.back();
    todo.pop_back();
    if (!seen.insert(file).second) continue;
    std::ifstream in(root / file);
    std::string line;
    while (std::getline(in, line)) {
      std::smatch m;
      if (!std::regex_search(line, m, include)) continue;
      const std::string target = m[1];
      if (!std::filesystem::exists(root / target)) continue;  // not one of ours
      reached_from.emplace(target, file);
      todo.push_back(target);
    }
  }
  for (const std::string& file : seen) {
    INFO(file << " (included from " << reached_from[file] << ")");
    CHECK_FALSE(file.starts_with("inference/"));
    CHECK_FALSE(file.starts_with("stdlib/"));
  }
  CHECK(seen.size() > 10);
}
