// End-to-end tests of the ppi executable: exit codes, streams and --json output.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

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
