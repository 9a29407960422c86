// End-to-end tests of the ppi executable: exit codes, streams and --json output.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "app_runner.hpp"

TEST_CASE("ppi --help and --version exit 0", "[cli]") {
  const auto help = run_ppi("--help");
  CHECK(help.status == 0);
  CHECK_THAT(help.out, Catch::Contains("solve") && Catch::Contains("--seed") && Catch::Contains("--json"));
  const auto version = run_ppi("--version");
  CHECK(version.status == 0);
  CHECK_THAT(version.out, Catch::StartsWith("ppi 0."));
  CHECK(run_ppi("solve --help").status == 0);
}

TEST_CASE("usage errors exit 2 with one sentence on stderr", "[cli]") {
  const auto none = run_ppi("");
  CHECK(none.status == 2);
  CHECK_THAT(none.err, Catch::StartsWith("ppi: error:"));
  CHECK(run_ppi("frobnicate").status == 2);
  CHECK(run_ppi("--threads 0 problems").status == 2);
  CHECK(run_ppi("problems --no-such-flag").status == 2);
}

TEST_CASE("ppi problems lists the built-ins, as text and JSON", "[cli]") {
  const auto text = run_ppi("problems");
  CHECK(text.status == 0);
  CHECK_THAT(text.out, Catch::Contains("builtin:tiger"));
  const auto json = run_ppi("problems --json");
  REQUIRE(json.status == 0);
  const auto j = nlohmann::json::parse(json.out);
  REQUIRE(j.is_array());
  CHECK(j[0]["name"] == "tiger");
  CHECK(j[0]["states"] == 2);
  CHECK(run_ppi("problems --quiet").out.empty());
}

TEST_CASE("ppi export writes canonical text that reads back identically", "[cli]") {
  const auto r = run_ppi("export builtin:tiger");
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("states:") && Catch::Contains("discount:"));
  const auto path = std::filesystem::temp_directory_path() / "ppi_cli_tiger.POMDP";
  std::ofstream(path) << r.out;
  const auto again = run_ppi("export " + path.string());
  std::filesystem::remove(path);
  REQUIRE(again.status == 0);
  CHECK(again.out == r.out);  // canonical text is a fixed point of read + write
}

TEST_CASE("malformed problem files exit 2 with file:line:col and a caret", "[cli]") {
  const auto path = std::filesystem::temp_directory_path() / "ppi_cli_bad.POMDP";
  {
    std::ofstream f(path);
    f << "discount: 0.95\nvalues: reward\nstates: 2\nactions: 1\nobservations: 1\nT: 0 : 0 : 5 1.0\n";
  }
  const auto r = run_ppi("export " + path.string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::StartsWith(path.string() + ":6:") && Catch::Contains("^"));
  CHECK(r.out.empty());
  std::filesystem::remove(path);
  const auto missing = run_ppi("export /no/such/file.POMDP");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.err, Catch::Contains("/no/such/file.POMDP"));
  const auto unknown = run_ppi("export builtin:tigre");
  CHECK(unknown.status == 2);
  CHECK_THAT(unknown.err, Catch::Contains("did you mean 'tiger'"));
}

TEST_CASE("ppi solve --json gives value, simulated return and policy size", "[cli]") {
  const auto r = run_ppi("solve builtin:tiger --json --episodes 300 --seed 4");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["planner"] == "pbvi");
  CHECK(j["value"].get<double>() > 10.0);
  CHECK(j["value"].get<double>() < 19.38);  // a 25-backup lower bound on V* = 19.37
  CHECK(j["simulated"]["episodes"] == 300);
  CHECK(j["alpha_vectors"].get<int>() >= 2);
  CHECK(j.contains("seconds"));
  // Same seed, same numbers.
  const auto again = nlohmann::json::parse(run_ppi("solve builtin:tiger --json --episodes 300 --seed 4").out);
  CHECK(again["simulated"]["mean"] == j["simulated"]["mean"]);
  CHECK(again["value"] == j["value"]);
}

TEST_CASE("ppi solve --out writes a policy that ppi evaluate reads back", "[cli]") {
  const auto dir = std::filesystem::temp_directory_path() / "ppi_cli_solve_out";
  std::filesystem::remove_all(dir);
  for (const std::string planner : {"pbvi", "bpi", "qmdp"}) {
    INFO(planner);
    const auto r = run_ppi("solve builtin:tiger --planner " + planner + " --episodes 200 --quiet --out " + dir.string());
    REQUIRE(r.status == 0);
    CHECK(r.out.empty());
    REQUIRE(std::filesystem::exists(dir / "policy.json"));
    REQUIRE(std::filesystem::exists(dir / "summary.json"));
    const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
    CHECK(summary["planner"] == planner);
    const auto e = run_ppi("evaluate " + (dir / "policy.json").string() + " builtin:tiger --episodes 200 --json");
    REQUIRE(e.status == 0);
    const auto j = nlohmann::json::parse(e.out);
    CHECK(j["simulated"]["mean"].get<double>() > 10.0);  // every planner finds the listen-then-open policy
  }
  // Exact evaluation of the BPI controller equals the value BPI reported.
  run_ppi("solve builtin:tiger --planner bpi --quiet --out " + dir.string());
  const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  const auto e = nlohmann::json::parse(run_ppi("evaluate " + (dir / "policy.json").string() + " builtin:tiger --exact --json").out);
  CHECK(e["exact"].get<double>() == Approx(summary["value"].get<double>()).epsilon(1e-9));
  // A policy for another problem is refused.
  const auto wrong = run_ppi("evaluate " + (dir / "policy.json").string() + " builtin:shuttle");
  CHECK(wrong.status == 2);
  CHECK_THAT(wrong.err, Catch::Contains("does not fit"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("impossible solver parameters exit 2", "[cli]") {
  CHECK(run_ppi("solve builtin:tiger --beliefs 0").status == 2);
  CHECK(run_ppi("solve builtin:tiger --backups -3").status == 2);
  CHECK(run_ppi("solve builtin:tiger --tolerance nan").status == 2);
  CHECK(run_ppi("solve builtin:tiger --planner sarsop").status == 2);
  CHECK(run_ppi("solve builtin:tiger --episodes 0").status == 2);
}
