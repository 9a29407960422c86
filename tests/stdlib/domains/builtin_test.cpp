#include <catch2/catch.hpp>

#include <tuple>

#include "domain_test_support.hpp"
#include "runtime/diagnostic.hpp"
#include "stdlib/domains/builtin.hpp"
#include "stdlib/problem_source.hpp"

using namespace ppi;
using namespace ppi::domain_tests;
using domains::make_builtin;

TEST_CASE("every built-in has the paper's size and satisfies every invariant", "[domains]") {
  // name → states, actions, observations
  const std::vector<std::tuple<std::string, int, int, int>> sizes = {
      {"tiger", 2, 3, 2},          {"network", 7, 4, 2},        {"shuttle", 8, 3, 5},
      {"gridworld", 26, 4, 16},    {"multicolored-gridworld", 26, 4, 64},
      {"follow", 26, 5, 6},        {"hallway", 60, 5, 21},      {"hallway2", 92, 5, 17},
      {"beach", 100, 5, 2},        {"rocksample", 257, 9, 2},   {"tag", 870, 5, 30},
      {"image-search", 16321, 10, 5},
  };
  REQUIRE(domains::builtin_problems().size() == sizes.size());
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const auto& [name, S, A, Z] = sizes[i];
    INFO(name);
    CHECK(domains::builtin_problems()[i].name == name);
    const Pomdp p = make_builtin(name);
    CHECK(p.num_states() == S);
    CHECK(p.num_actions() == A);
    CHECK(p.num_observations() == Z);
    CHECK_NOTHROW(p.validate(1e-12));
    CHECK(p.discount == 0.95);
    CHECK(max_difference(p, make_builtin(name)) == 0.0);  // deterministic
  }
}

TEST_CASE("parameterised built-ins validate in every variant", "[domains]") {
  for (const char* spec :
       {"gridworld(variant=matlab25)", "multicolored-gridworld(colours=action)", "multicolored-gridworld(colours=random)",
        "multicolored-gridworld(size=10)", "rocksample(5,5)", "rocksample(5,7)", "rocksample(3, 2)", "rocksample(n=6, k=0)",
        "tag(variant=sarsop)"}) {
    INFO(spec);
    CHECK_NOTHROW(make_builtin(spec).validate(1e-12));
  }
  CHECK(make_builtin("gridworld(variant=matlab25)").num_states() == 25);
  CHECK(make_builtin("multicolored-gridworld(size=10)").num_states() == 101);
  CHECK(make_builtin("rocksample(7,8)").num_states() == 12545);
  CHECK(make_builtin("rocksample(7,8)").num_actions() == 13);
}

TEST_CASE("built-in parameters: named, positional, defaults, spaces", "[domains]") {
  const Pomdp d = make_builtin("rocksample");
  CHECK(max_difference(d, make_builtin("rocksample(4,4)")) == 0.0);
  CHECK(max_difference(d, make_builtin("rocksample(n=4, k=4)")) == 0.0);
  CHECK(max_difference(d, make_builtin(" rocksample ( k = 4 , n = 4 ) ")) == 0.0);
  CHECK(max_difference(d, make_builtin("rocksample(4)")) == 0.0);
  CHECK(max_difference(d, make_builtin("rocksample()")) == 0.0);
  CHECK(make_builtin("rocksample(5, k=3)").num_states() == 25 * 8 + 1);
  CHECK(max_difference(load_problem("builtin:rocksample(n=4,k=4)"), d) == 0.0);
}

TEST_CASE("bad built-in names and parameters are usage errors that say what is wrong", "[domains]") {
  using Catch::Contains;
  CHECK_THROWS_MATCHES(make_builtin("rocksampel"), UsageError, Catch::Message("unknown built-in problem 'rocksampel'; did you mean 'rocksample'?"));
  CHECK_THROWS_AS(make_builtin("nothing-like-it"), UsageError);
  CHECK_THROWS_WITH(make_builtin("rocksample(m=4)"), Contains("rocksample has no parameter 'm' (it takes n, k); did you mean 'n'?"));
  CHECK_THROWS_WITH(make_builtin("tiger(n=4)"), Contains("tiger has no parameter 'n' (it takes none)"));
  CHECK_THROWS_WITH(make_builtin("tiger(4)"), Contains("tiger takes 0 parameters, got 1"));
  CHECK_THROWS_WITH(make_builtin("rocksample(n=1)"), Contains("rocksample: n = 1 is outside 2..20"));
  CHECK_THROWS_WITH(make_builtin("rocksample(n=four)"), Contains("rocksample: n must be a whole number, not 'four'"));
  CHECK_THROWS_WITH(make_builtin("rocksample(n=4, n=5)"), Contains("n is given twice"));
  CHECK_THROWS_WITH(make_builtin("rocksample(n=4, 5)"), Contains("positional value follows a named one"));
  CHECK_THROWS_WITH(make_builtin("rocksample(n=)"), Contains("n has no value"));
  CHECK_THROWS_WITH(make_builtin("rocksample(n=4,)"), Contains("rocksample: empty parameter in '(n=4,)'"));
  CHECK_THROWS_WITH(make_builtin("rocksample(2, 4)"), Contains("k = 4 rocks do not fit on 4 cells"));
  CHECK_THROWS_WITH(make_builtin("rocksample(20, 17)"), Contains("would have 52428801 states"));
  CHECK_THROWS_WITH(make_builtin("rocksample(4,4"), Contains("malformed built-in"));
  CHECK_THROWS_WITH(make_builtin("tag(variant=sarsp)"), Contains("variant must be one of rule, sarsop, not 'sarsp'; did you mean 'sarsop'?"));
  CHECK_THROWS_AS(load_problem("builtin:tag(variant=x)"), UsageError);
}

// Build time is measured by bench/, not asserted here (no timed unit tests).
TEST_CASE("the large built-ins are sparse", "[domains]") {
  for (const char* name : {"image-search", "tag"}) {
    INFO(name);
    const Pomdp p = make_builtin(name);
    for (const auto& T : p.T) CHECK(T.nonZeros() <= 4L * p.num_states());
  }
}
