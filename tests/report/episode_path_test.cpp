// Pictures of episodes (report/episode_path.hpp): the run directory's paths/ files read back —
// the first and the last update of the lowest trial — drawn, and a malformed file named.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "engine/run_directory.hpp"
#include "report/episode_path.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"

namespace fs = std::filesystem;
using namespace ppi;
using namespace ppi::report;

TEST_CASE("episode pictures: the first and last update of the lowest trial are read back and drawn", "[report]") {
  const fs::path d = fs::temp_directory_path() / ("ppi_paths_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const std::vector<Polyline> walls = {{{0, 0}, {4, 0}}, {{0, 1}, {4, 1}}};
  const auto pose = [](double x) { return Polyline{{x, 0.5}, {x - 0.2, 0.5}, {x - 0.4, 0.5}}; };
  for (const auto& [trial, update, x] : std::vector<std::tuple<int, int, double>>{{2, 1, 1.0}, {3, 1, 1.0}, {2, 3, 2.0}, {2, 2, 1.5}})
    for (const auto& [rel, text] : RunDirectory::path_files(trial, update, walls, {pose(x), pose(x + 0.1), pose(x + 0.2)}))
      write_file_atomic(d / rel, text);
  const std::optional<RecordedPaths> p = read_paths(d);
  REQUIRE(p);
  REQUIRE(p->scenery.size() == 2);
  CHECK(p->scenery[1] == Points{{0, 1}, {4, 1}});
  REQUIRE(p->episodes.size() == 2);
  CHECK(p->episodes[0].label == "trial 2, after update 1");
  CHECK(p->episodes[1].label == "trial 2, after update 3");
  REQUIRE(p->episodes[1].poses.size() == 3);
  CHECK(p->episodes[1].poses[2].front().first == Approx(2.2));
  if (gnuplot_available()) {
    draw(path_plot(*p), d / "path");
    CHECK(fs::file_size(d / "path.png") > 1000);
    CHECK_THAT(read_file(d / "path.svg").value_or(""), Catch::Contains("<svg"));
  }
  CHECK_FALSE(read_paths(d / "nowhere"));
  std::ofstream(d / "paths" / "trial-2-update-1.csv") << "step,point,x,y\n0,0,1.0\n";
  CHECK_THROWS_WITH(read_paths(d), Catch::Contains("trial-2-update-1.csv:2: expected"));
  fs::remove_all(d);
}
