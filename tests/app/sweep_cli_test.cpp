// `ppi sweep` from the command line: a grid of problems x approaches gives a run directory per cell
// (each the same as `ppi infer` of that cell's spec), one combined Table 1 and per-problem curves;
// a killed sweep resumes as a whole to the files of a sweep never stopped; and the refusals.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <csignal>
#include <filesystem>
#include <string>

#include "app/app_runner.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kProtocol =
    "experiment { trials = 2; iterations = 150; update_every = 50; episode_cap = 20; test_episodes = 4; }\n"
    "plan pbvi(beliefs = 30, backups = 5);\n";
const std::string kSweep = kProtocol +
                           "sweep {\n  environment = tiger, network;\n"
                           "  infer = ipomdp(burnin = 10, samples = 4, thin = 2), em(restarts = 1);\n}\n";

/// Every file a cell's results are made of, and the sweep's own table.
std::vector<std::string> result_files() {
  std::vector<std::string> out = {"table.md", "table.csv"};
  for (const char* cell : {"tiger-ipomdp", "tiger-em", "network-ipomdp", "network-em"})
    for (const char* f : {"curves.csv", "summary.json", "trace/trial-1.csv", "trace/trial-2.csv", "trace/trial-1-weights.csv"})
      out.push_back(std::string("cells/") + cell + "/" + f);
  return out;
}

}  // namespace

TEST_CASE("ppi sweep: a cell per problem and approach, one Table 1, curves per problem", "[cli][sweep]") {
  const fs::path d = fresh_dir("ppi_sweep_cli");
  const fs::path spec = write_file_in(d, "grid.ppl", kSweep);
  const auto r = run_ppi("sweep " + spec.string() + " --out " + (d / "out").string() + " --threads 2");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("| problem | trials | reward | iPOMDP | EM | random | true model |") &&
                        Catch::Contains("| tiger | 2 | cumulative |") && Catch::Contains("| network | 2 | cumulative |"));
  CHECK_THAT(r.err, Catch::Contains("ppi sweep: cell 3 of 4: network-ipomdp (environment = network, infer = ipomdp(burnin = 10"));
  for (const char* f : {"sweep.json", "table.md", "table.csv", "report.html", "curves-tiger.png", "curves-network.svg"})
    CHECK(fs::exists(d / "out" / f));
  const auto sweep = nlohmann::json::parse(slurp(d / "out" / "sweep.json"));
  CHECK(sweep["format"] == "ppi-sweep");
  CHECK(sweep["status"] == "complete");
  REQUIRE(sweep["cells"].size() == 4);
  CHECK(sweep["cells"][1]["name"] == "tiger-em");
  CHECK(sweep["cells"][1]["status"] == "complete");
  // A cell is an ordinary run: the same curves as ppi infer of the cell's spec with the same seed.
  const fs::path cell_spec = write_file_in(d, "cell.ppl", kProtocol + "environment env = network;\ninfer em { restarts = 1; }\n");
  REQUIRE(run_ppi("infer " + cell_spec.string() + " --out " + (d / "single").string() + " -q").status == 0);
  CHECK(slurp(d / "single" / "curves.csv") == slurp(d / "out" / "cells" / "network-em" / "curves.csv"));
  const auto cell_run = nlohmann::json::parse(slurp(d / "out" / "cells" / "network-em" / "run.json"));
  CHECK(cell_run["status"] == "complete");
  CHECK_FALSE(cell_run.contains("variant"));
  // ppi report takes the sweep directory for its cells.
  const auto rep = run_ppi("report " + (d / "out").string() + " --no-plots --out " + (d / "rep").string());
  INFO(rep.err);
  CHECK(rep.status == 0);
  CHECK(slurp(d / "rep" / "table.md") == slurp(d / "out" / "table.md"));
  // ppi check lists the cells.
  const auto check = run_ppi("check " + spec.string());
  CHECK(check.status == 0);
  CHECK_THAT(check.out, Catch::Contains("OK (a sweep of 4 cells)") && Catch::Contains("network-em"));
  fs::remove_all(d);
}

TEST_CASE("ppi sweep: an approach twice on its axis gets a column per setting", "[cli][sweep]") {
  const fs::path d = fresh_dir("ppi_sweep_variant");
  const fs::path spec = write_file_in(d, "grid.ppl", kProtocol + "sweep { infer = em(restarts = 1), em(restarts = 2); }\n");
  const auto ok = run_ppi("sweep " + spec.string() + " --out " + (d / "out").string() + " --set experiment.trials=1");
  INFO(ok.err);
  REQUIRE(ok.status == 0);
  CHECK_THAT(ok.out, Catch::Contains("| EM (restarts = 1) | EM (restarts = 2) |"));
  const auto run = nlohmann::json::parse(slurp(d / "out" / "cells" / "em_restarts_1" / "run.json"));
  CHECK(run["variant"] == "restarts = 1");
  CHECK(run["overrides"] == nlohmann::json::array({"experiment.trials=1"}));
  fs::remove_all(d);
}

TEST_CASE("ppi sweep --resume after SIGKILLs gives the files of a sweep never stopped", "[cli][sweep]") {
  const fs::path d = fresh_dir("ppi_sweep_resume");
  const fs::path spec = write_file_in(d, "grid.ppl", kSweep);
  const std::string flags = " --threads 2 -q";
  REQUIRE(run_ppi("sweep " + spec.string() + " --out " + (d / "ref").string() + flags).status == 0);
  const fs::path dir = d / "killed";
  FixedSequence kill_points(777);
  int kills = 0;
  while (kills < 8) {
    const bool started = fs::exists(dir / "sweep.json");
    const int status = run_and_kill("sweep " + spec.string() + (started ? " --resume " : " --out ") + dir.string() + flags,
                                    0.1 + 1.5 * kill_points.next());
    if (status == 128 + SIGKILL) {
      ++kills;
      if (fs::exists(dir / "sweep.json")) CHECK(nlohmann::json::parse(slurp(dir / "sweep.json"))["format"] == "ppi-sweep");
      continue;
    }
    REQUIRE(status == 0);  // it finished before its kill: start again
    fs::remove_all(dir);
  }
  const auto last = run_ppi("sweep " + spec.string() + (fs::exists(dir / "sweep.json") ? " --resume " : " --out ") + dir.string() + flags);
  INFO(last.err);
  REQUIRE(last.status == 0);
  for (const std::string& f : result_files()) {
    INFO(f);
    CHECK(slurp(dir / f) == slurp(d / "ref" / f));
  }
  CHECK(nlohmann::json::parse(slurp(dir / "sweep.json"))["status"] == "complete");
  // The refusals: another seed, a directory holding a sweep, a spec without a sweep, a sweep given to ppi infer.
  const auto seed = run_ppi("sweep " + spec.string() + " --resume " + dir.string() + " --seed 9");
  CHECK(seed.status == 2);
  CHECK_THAT(seed.err, Catch::Contains("its seed differs"));
  const auto again = run_ppi("sweep " + spec.string() + " --out " + dir.string());
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Catch::Contains("already holds a sweep"));
  const fs::path plain = write_file_in(d, "plain.ppl", "infer ipomdp;\n");
  const auto no_sweep = run_ppi("sweep " + plain.string());
  CHECK(no_sweep.status == 2);
  CHECK_THAT(no_sweep.err, Catch::Contains("has no sweep { ... } statement"));
  const auto infer = run_ppi("infer " + spec.string());
  CHECK(infer.status == 2);
  CHECK_THAT(infer.err, Catch::Contains("grid.ppl:3:1: error: this spec is a sweep"));
  fs::remove_all(d);
}

TEST_CASE("ppi sweep --time-limit leaves later cells not started, and --resume finishes them", "[cli][sweep]") {
  const fs::path d = fresh_dir("ppi_sweep_time_limit");
  const fs::path spec = write_file_in(d, "grid.ppl", kSweep);
  // A limit shorter than any cell: the cell running when it passes stops at an update boundary
  // (whichever cell that is on this machine; none when it passes between two cells), the cells
  // after it do not start.
  const auto r = run_ppi("sweep " + spec.string() + " --out " + (d / "out").string() + " --time-limit 0.05 -q");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto sweep = nlohmann::json::parse(slurp(d / "out" / "sweep.json"));
  CHECK(sweep["status"] == "time_limit");
  const auto& cells = sweep["cells"];
  std::size_t stopped = 0;
  while (stopped < cells.size() && cells[stopped]["status"] == "complete") ++stopped;
  REQUIRE(stopped + 1 < cells.size());
  CHECK((cells[stopped]["status"] == "time_limit" || cells[stopped]["status"] == "not started"));
  for (std::size_t i = stopped + 1; i < cells.size(); ++i) {
    INFO(cells[i].dump());
    CHECK(cells[i]["status"] == "not started");
    CHECK_FALSE(fs::exists(d / "out" / "cells" / cells[i]["name"].get<std::string>()));
  }
  const auto done = run_ppi("sweep " + spec.string() + " --resume " + (d / "out").string() + " -q");
  INFO(done.err);
  REQUIRE(done.status == 0);
  const auto after = nlohmann::json::parse(slurp(d / "out" / "sweep.json"));
  CHECK(after["status"] == "complete");
  for (const auto& cell : after["cells"]) CHECK(cell["status"] == "complete");
  REQUIRE(run_ppi("sweep " + spec.string() + " --out " + (d / "ref").string() + " -q").status == 0);
  for (const std::string& f : result_files()) {
    INFO(f);
    CHECK(slurp(d / "out" / f) == slurp(d / "ref" / f));
  }
  fs::remove_all(d);
}

TEST_CASE("ppi sweep --cells runs only the matching cells, and --resume --cells adds the others", "[cli][sweep]") {
  const fs::path d = fresh_dir("ppi_sweep_cells");
  const fs::path spec = write_file_in(d, "grid.ppl", kSweep);
  const auto r = run_ppi("sweep " + spec.string() + " --out " + (d / "out").string() + " --cells '*-em' -q");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto sweep = nlohmann::json::parse(slurp(d / "out" / "sweep.json"));
  CHECK(sweep["status"] == "partial");
  for (const auto& cell : sweep["cells"]) {
    INFO(cell["name"]);
    const bool em = cell["name"].get<std::string>().find("-em") != std::string::npos;
    CHECK(cell["status"] == (em ? "complete" : "not started"));
    CHECK(fs::exists(d / "out" / "cells" / cell["name"].get<std::string>()) == em);
  }
  const auto rest = run_ppi("sweep " + spec.string() + " --resume " + (d / "out").string() + " --cells tiger-ipomdp --cells network-ipomdp -q");
  INFO(rest.err);
  REQUIRE(rest.status == 0);
  const auto after = nlohmann::json::parse(slurp(d / "out" / "sweep.json"));
  CHECK(after["status"] == "complete");
  REQUIRE(run_ppi("sweep " + spec.string() + " --out " + (d / "ref").string() + " -q").status == 0);
  for (const std::string& f : result_files()) {
    INFO(f);
    CHECK(slurp(d / "out" / f) == slurp(d / "ref" / f));
  }
  // A pattern that matches nothing is refused before anything runs, naming the cells.
  const auto none = run_ppi("sweep " + spec.string() + " --out " + (d / "none").string() + " --cells 'hallway-*'");
  CHECK(none.status != 0);
  CHECK_THAT(none.err, Catch::Contains("no cell of the sweep matches") && Catch::Contains("tiger-ipomdp, tiger-em"));
  CHECK_FALSE(fs::exists(d / "none" / "sweep.json"));
  fs::remove_all(d);
}
