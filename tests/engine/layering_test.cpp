// The folders are layers (docs/architecture.md): a folder includes only itself and the folders
// below it. This test reads every source file and fails on an #include that goes upwards.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

namespace {

const std::map<std::string, std::set<std::string>> kMayInclude = {
    {"runtime", {"runtime"}},
    {"stdlib", {"stdlib", "runtime"}},
    {"inference", {"inference", "runtime"}},
    {"engine", {"engine", "inference", "stdlib", "runtime"}},
    {"lang", {"lang", "engine", "inference", "stdlib", "runtime"}},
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
