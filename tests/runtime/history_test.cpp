#include <catch2/catch.hpp>

#include <sstream>

#include "runtime/diagnostic.hpp"
#include "runtime/history.hpp"

using namespace ppi;

TEST_CASE("datasets round-trip through JSON Lines", "[history]") {
  Dataset d;
  d.histories.push_back({Source::agent, {{0, 1, -1.0}, {2, 0, 10.0}}});
  d.histories.push_back({Source::expert, {{1, 1, 0.5}}});
  d.histories.push_back({Source::agent, {}});
  std::stringstream ss;
  d.write_jsonl(ss);
  const Dataset back = Dataset::read_jsonl(ss, "d.jsonl");
  CHECK(back == d);
  CHECK(d.num_steps() == 3);
  CHECK(d.num_steps(Source::expert) == 1);
  CHECK(d.only(Source::agent).histories.size() == 2);
}

TEST_CASE("malformed history lines name the line", "[history]") {
  auto parse = [](const std::string& text) {
    std::istringstream in(text);
    return Dataset::read_jsonl(in, "h.jsonl");
  };
  const std::string good = R"({"source":"agent","actions":[0],"observations":[1],"rewards":[-1]})";
  CHECK_THROWS_WITH(parse(good + "\n{\"source\":\"alien\",\"actions\":[],\"observations\":[],\"rewards\":[]}\n"),
                    Catch::StartsWith("h.jsonl:2:1: error: source must be \"agent\" or \"expert\""));
  CHECK_THROWS_WITH(parse(good + "\n\n{\"actions\":[0,1],\"observations\":[1],\"rewards\":[0]}"),
                    Catch::StartsWith("h.jsonl:3:1: error: actions, observations and rewards differ in length"));
  CHECK_THROWS_WITH(parse("{\"actions\": [0"), Catch::StartsWith("h.jsonl:1:"));
  CHECK_THROWS_AS(parse("[1,2]"), InputError);
  CHECK_THROWS_WITH(parse(R"({"actions":[-1],"observations":[1],"rewards":[0]})"), Catch::Contains("negative or too large index"));
  // Found by fuzz/history_fuzzer.cpp: each was an uncaught exception or a silent wrap-around.
  CHECK_THROWS_WITH(parse(good + "\n2e999999"), Catch::StartsWith("h.jsonl:2:1: error: malformed JSON") && Catch::Contains("number overflow"));
  CHECK_THROWS_WITH(parse(R"({"source":[1],"actions":[],"observations":[],"rewards":[]})"),
                    Catch::StartsWith("h.jsonl:1:1: error: source must be a string"));
  CHECK_THROWS_WITH(parse(R"({"actions":[4294967296],"observations":[1],"rewards":[0]})"), Catch::Contains("too large index"));
  CHECK_THROWS_WITH(parse(R"({"actions":[0],"observations":[18446744073709551615],"rewards":[0]})"), Catch::Contains("too large index"));
}
