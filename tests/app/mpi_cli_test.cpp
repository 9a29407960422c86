// `mpirun -n K ppi infer|sweep`: trials spread over K ranks, rank 0 writing, the result files
// byte-identical to a single-process run with the same seed (2 and 3 ranks on one machine with
// --oversubscribe). Built only with Open MPI (PPI_MPIRUN) and not under the sanitizers.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <csignal>
#include <fstream>
#include <filesystem>
#include <string>

#include "app/app_runner.hpp"

namespace fs = std::filesystem;

#ifdef PPI_MPIRUN

namespace {

const std::string kSpec =
    "experiment { trials = 5; iterations = 150; update_every = 50; episode_cap = 20; test_episodes = 4; }\n"
    "plan pbvi(beliefs = 30, backups = 5);\n";

/// The start of `mpirun -n K ppi` on this machine (as root too: CI runs as root).
std::string mpirun(int ranks) {
  return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + std::string(PPI_MPIRUN) + " -n " + std::to_string(ranks) +
         " --oversubscribe " + std::string(PPI_EXE) + " ";
}

RunResult run_mpi(int ranks, const std::string& args) { return run_command(mpirun(ranks) + args); }

/// The files of a run that must not depend on how it ran.
std::vector<std::string> run_files(int trials) {
  std::vector<std::string> out = {"curves.csv", "summary.json", "table.md", "table.csv"};
  for (int t = 1; t <= trials; ++t) {
    out.push_back("trace/trial-" + std::to_string(t) + ".csv");
    out.push_back("trace/trial-" + std::to_string(t) + "-weights.csv");
  }
  return out;
}

}  // namespace

TEST_CASE("mpirun -n 2 and -n 3 ppi infer write the files of a single-process run", "[cli][mpi]") {
  const fs::path d = fresh_dir("ppi_mpi_infer");
  const fs::path spec = write_file_in(d, "run.ppl", kSpec + "infer joint { burnin = 10; samples = 4; thin = 2; }\n");
  REQUIRE(run_ppi("infer " + spec.string() + " --out " + (d / "single").string() + " -q --save-samples").status == 0);
  for (int ranks : {2, 3}) {
    const fs::path out = d / ("ranks" + std::to_string(ranks));
    const auto r = run_mpi(ranks, "infer " + spec.string() + " --out " + out.string() + " --save-samples");
    INFO(ranks << " ranks: " << r.err);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("| tiger | 5 | cumulative |"));  // rank 0 prints the table, once
    CHECK(r.out.find("| tiger | 5 | cumulative |") == r.out.rfind("| tiger | 5 | cumulative |"));
    for (const std::string& f : run_files(5)) {
      INFO(f);
      CHECK(slurp(out / f) == slurp(d / "single" / f));
    }
    // Every trial's checkpoint and saved samples reached rank 0.
    for (int t = 1; t <= 5; ++t) CHECK(fs::exists(out / "checkpoint" / ("trial-" + std::to_string(t) + ".json")));
    CHECK(slurp(out / "samples" / "trial-5" / "update-02" / "weights.csv") == slurp(d / "single" / "samples" / "trial-5" / "update-02" / "weights.csv"));
    CHECK(slurp(out / "samples" / "trial-2" / "update-01" / "model-001.POMDP") ==
          slurp(d / "single" / "samples" / "trial-2" / "update-01" / "model-001.POMDP"));
    const auto run = nlohmann::json::parse(slurp(out / "run.json"));
    CHECK(run["ranks"] == ranks);
    CHECK(run["status"] == "complete");
  }
  fs::remove_all(d);
}

TEST_CASE("mpirun -n 2 and -n 3 ppi sweep write the files of a single-process sweep", "[cli][mpi]") {
  const fs::path d = fresh_dir("ppi_mpi_sweep");
  const fs::path spec = write_file_in(d, "grid.ppl", kSpec + "sweep { environment = tiger, shuttle; infer = ipomdp(burnin = 10, samples = 4, thin = 2), em(restarts = 1); }\n");
  REQUIRE(run_ppi("sweep " + spec.string() + " --out " + (d / "single").string() + " -q").status == 0);
  for (int ranks : {2, 3}) {
    const fs::path out = d / ("ranks" + std::to_string(ranks));
    const auto r = run_mpi(ranks, "sweep " + spec.string() + " --out " + out.string() + " -q");
    INFO(ranks << " ranks: " << r.err);
    REQUIRE(r.status == 0);
    CHECK(slurp(out / "table.md") == slurp(d / "single" / "table.md"));
    for (const char* cell : {"tiger-ipomdp", "tiger-em", "shuttle-ipomdp", "shuttle-em"})
      for (const std::string& f : run_files(5)) {
        INFO(cell << "/" << f);
        CHECK(slurp(out / "cells" / cell / f) == slurp(d / "single" / "cells" / cell / f));
      }
    CHECK(nlohmann::json::parse(slurp(out / "sweep.json"))["status"] == "complete");
  }
  fs::remove_all(d);
}

TEST_CASE("mpirun ppi infer stopped, then resumed on another number of ranks, gives the single-process files", "[cli][mpi]") {
  const fs::path d = fresh_dir("ppi_mpi_resume");
  const std::string longer = "experiment { trials = 5; iterations = 900; update_every = 50; episode_cap = 20; test_episodes = 4; }\n"
                             "plan pbvi(beliefs = 30, backups = 5);\ninfer ipomdp { burnin = 100; samples = 10; thin = 3; }\n";
  const fs::path spec = write_file_in(d, "run.ppl", longer);
  REQUIRE(run_ppi("infer " + spec.string() + " --out " + (d / "single").string() + " -q").status == 0);
  const fs::path out = d / "stopped";
  // SIGTERM to mpirun once rank 0 has written a few updates (mpirun then ends every rank at once):
  // what rank 0 has written is a resumable run.
  const std::string run = mpirun(3) + "infer " + spec.string() + " --out " + out.string() + " -q </dev/null >/dev/null 2>&1";
  const std::string stop_later = "sh -c '" + run + " & p=$!; while kill -0 $p 2>/dev/null && ! grep -qE \"updates_done\\\": ([3-9]|[1-9][0-9])\" " +
                                 (out / "run.json").string() + " 2>/dev/null; do sleep 0.05; done; kill -TERM $p; wait $p'";
  std::system(stop_later.c_str());
  const bool stopped = fs::exists(out / "run.json") && nlohmann::json::parse(slurp(out / "run.json"))["status"] != "complete";
  REQUIRE(stopped);
  const auto r = run_mpi(2, "infer " + spec.string() + " --resume " + out.string() + " -q");
  INFO(r.err);
  REQUIRE(r.status == 0);
  for (const std::string& f : run_files(5)) {
    INFO(f);
    CHECK(slurp(out / f) == slurp(d / "single" / f));
  }
  CHECK(nlohmann::json::parse(slurp(out / "run.json"))["resumes"] == 1);
  fs::remove_all(d);
}

TEST_CASE("mpirun: commands other than infer and sweep run on rank 0 alone", "[cli][mpi]") {
  const auto r = run_mpi(2, "problems");
  CHECK(r.status == 0);
  CHECK(r.out == run_ppi("problems").out);  // printed once
}

#endif  // PPI_MPIRUN
