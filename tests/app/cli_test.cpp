// End-to-end tests of the ppi executable: exit codes, streams and --json output.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <fmt/format.h>

#include <algorithm>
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
  // The simulators follow the tables, with their symbols and episode rule.
  CHECK_THAT(text.out, Catch::Contains("snake") && Catch::Contains("simulator  16 actions   9 observations"));
  CHECK(j.back()["name"] == "snake");
  CHECK(j.back()["kind"] == "simulator");
  CHECK(j.back()["observations"] == 9);
  CHECK(j.back()["rewards"].size() == 8);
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
  CHECK(j["value"].get<double>() < 19.38);  // the 25-step value V_Γ(b0), below V* = 19.37
  CHECK(j["value_kind"] == "25-step value");
  CHECK(j["simulated"]["episodes"] == 300);
  CHECK(j["alpha_vectors"].get<int>() >= 2);
  CHECK(j.contains("seconds"));
  // The policy graph of the vectors, evaluated exactly: tiger's listen-until-two controller.
  CHECK(j["controller"]["nodes"] == 5);
  CHECK(j["controller"]["value_kind"] == "exact");
  CHECK(j["controller"]["value"].get<double>() == Approx(19.3714).margin(1e-3));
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

TEST_CASE("ppi solve says what its value is", "[cli]") {
  const auto pbvi = run_ppi("solve builtin:tiger --episodes 50");
  REQUIRE(pbvi.status == 0);
  CHECK_THAT(pbvi.out, Catch::Contains("V_Γ(b0), the value of the 25-backup vector set (a lower bound on the 25-step optimum"));
  CHECK_THAT(pbvi.out, Catch::Contains("19.3714 exact value of its policy graph (5 nodes; a lower bound on the optimal value)"));
  CHECK_THAT(pbvi.out, !Catch::Contains("(lower bound)"));
  const auto fewer = run_ppi("solve builtin:tiger --episodes 50 --backups 10");
  CHECK_THAT(fewer.out, Catch::Contains("the value of the 10-backup vector set (a lower bound on the 10-step optimum"));
  const auto blind_init = run_ppi("solve builtin:tiger --episodes 50 --init blind --json");
  REQUIRE(blind_init.status == 0);
  const auto blind_json = nlohmann::json::parse(blind_init.out);
  CHECK(blind_json["value_kind"] == "lower bound");
  // A lower bound indeed: above always listening (−1/(1−γ) = −20), below V* = 19.3714.
  CHECK(blind_json["value"].get<double>() > -20.0);
  CHECK(blind_json["value"].get<double>() < 19.3714);
  const auto blind_text = run_ppi("solve builtin:tiger --episodes 50 --init blind");
  CHECK_THAT(blind_text.out, Catch::Contains(fmt::format("{:.4f} = V_Γ(b0), a lower bound on the optimal value (Γ_0 = the blind policies' values)",
                                                         blind_json["value"].get<double>())));
  const auto bpi = run_ppi("solve builtin:tiger --planner bpi --episodes 50");
  REQUIRE(bpi.status == 0);
  CHECK_THAT(bpi.out, Catch::Contains("start        19.3714 exact value of PBVI's policy graph (5 vectors; 5 of its 5 nodes)"));
  CHECK_THAT(bpi.out, Catch::Contains("(exact)"));
  const auto blind = run_ppi("solve builtin:tiger --planner bpi --start blind --episodes 50");
  REQUIRE(blind.status == 0);
  CHECK_THAT(blind.out, Catch::Contains("start        one node repeating the best blind action"));
}

TEST_CASE("ppi solve --planner bpi starts from PBVI's policy graph, --start blind from one node", "[cli]") {
  // Shuttle: from one blind node BPI stays at 0 (no escape finds an improving node), from the
  // policy graph it starts at the optimum 32.89.
  const auto graph = nlohmann::json::parse(run_ppi("solve builtin:shuttle --planner bpi --iterations 1 --episodes 50 --json").out);
  CHECK(graph["start"]["controller"] == "pbvi");
  CHECK(graph["start"]["nodes"].get<int>() <= 20);
  CHECK(graph["start"]["value"].get<double>() == Approx(32.8897).margin(1e-3));
  CHECK(graph["value"].get<double>() >= graph["start"]["value"].get<double>() - 1e-8);
  CHECK(graph["value_kind"] == "exact");
  const auto blind = nlohmann::json::parse(run_ppi("solve builtin:shuttle --planner bpi --iterations 1 --episodes 50 --start blind --json").out);
  CHECK(blind["start"]["controller"] == "blind");
  CHECK(blind["value"].get<double>() < 1.0);
  CHECK(run_ppi("solve builtin:tiger --planner bpi --start sarsop").status == 2);
}

TEST_CASE("ppi solve --planner pbvi --out writes the controller as FSC JSON and .pg, and ppi evaluate reads both", "[cli]") {
  const auto dir = fresh_dir("ppi_cli_solve_pg");
  const auto r = run_ppi("solve builtin:rocksample --episodes 20 --json --out " + dir.string());
  REQUIRE(r.status == 0);
  const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  const double controller = summary["controller"]["value"].get<double>();
  REQUIRE(std::filesystem::exists(dir / "controller.json"));
  REQUIRE(std::filesystem::exists(dir / "controller.pg"));
  // One .pg line per node, each with |O| = 2 successors; RockSample's moves never report 'bad': '-'.
  const std::string pg = slurp(dir / "controller.pg");
  CHECK(std::count(pg.begin(), pg.end(), '\n') == summary["controller"]["nodes"].get<int>());
  CHECK(pg.find(" -") != std::string::npos);
  for (const char* file : {"controller.json", "controller.pg"}) {
    INFO(file);
    const auto e = run_ppi("evaluate " + (dir / file).string() + " builtin:rocksample --exact --episodes 20 --json");
    REQUIRE(e.status == 0);
    const auto j = nlohmann::json::parse(e.out);
    CHECK(j["kind"] == "fsc");
    CHECK(j["exact"].get<double>() == Approx(controller).epsilon(1e-9));
  }
  // A .pg file is read against the problem: shuttle has 5 observations, the lines hold 2.
  const auto wrong = run_ppi("evaluate " + (dir / "controller.pg").string() + " builtin:shuttle");
  CHECK(wrong.status == 2);
  CHECK_THAT(wrong.err, Catch::StartsWith((dir / "controller.pg").string() + ":1:") && Catch::Contains("^"));
  CHECK(run_ppi("evaluate " + (dir / "controller.pg").string() + " builtin:rocksample --start-node 100000").status == 2);
  CHECK(run_ppi("evaluate " + (dir / "missing.pg").string() + " builtin:rocksample").status == 2);
  std::filesystem::remove_all(dir);
}

TEST_CASE("impossible solver parameters exit 2", "[cli]") {
  CHECK(run_ppi("solve builtin:tiger --beliefs 0").status == 2);
  CHECK(run_ppi("solve builtin:tiger --backups -3").status == 2);
  CHECK(run_ppi("solve builtin:tiger --tolerance nan").status == 2);
  CHECK(run_ppi("solve builtin:tiger --planner sarsop").status == 2);
  CHECK(run_ppi("solve builtin:tiger --episodes 0").status == 2);
  // The planner flags are the entries' parameters, checked against the chosen planner's own.
  const auto range = run_ppi("solve builtin:tiger --beliefs 0");
  CHECK_THAT(range.err, Catch::Contains("--beliefs=0: out of range (expected whole number in [1, 10000000])"));
  const auto other = run_ppi("solve builtin:tiger --planner qmdp --beliefs 10");
  CHECK(other.status == 2);
  CHECK_THAT(other.err, Catch::Contains("planner 'qmdp' has no parameter 'beliefs'"));
  CHECK(run_ppi("solve builtin:tiger --planner qmdp --tolerance 0").status == 2);  // qmdp's tolerance is > 0
}

TEST_CASE("ppi solve: a planner flag sets the chosen planner's parameter of that name", "[cli]") {
  // --iterations is BPI's sweeps and QMDP's cap on value iteration: one sweep of QMDP's value
  // iteration stops it long before convergence, so its value differs from the converged one.
  const auto converged = run_ppi("solve builtin:tiger --planner qmdp --episodes 10 --json");
  const auto capped = run_ppi("solve builtin:tiger --planner qmdp --iterations 1 --episodes 10 --json");
  REQUIRE(converged.status == 0);
  REQUIRE(capped.status == 0);
  const auto a = nlohmann::json::parse(converged.out), b = nlohmann::json::parse(capped.out);
  CHECK(b["iterations"].get<int>() == 1);
  CHECK(a["iterations"].get<int>() > 1);
  CHECK(a["value"].get<double>() != b["value"].get<double>());
  // pbvi's flags shape BPI's start: PBVI with one backup gives the one-step rewards' vectors.
  const auto bpi = run_ppi("solve builtin:tiger --planner bpi --iterations 0 --beliefs 1 --backups 1 --episodes 10 --json");
  REQUIRE(bpi.status == 0);
  const auto start = nlohmann::json::parse(bpi.out)["start"];
  CHECK(start["pbvi_value_kind"].get<std::string>() == "1-step value");
  CHECK(start["alpha_vectors"].get<int>() == 3);
}
