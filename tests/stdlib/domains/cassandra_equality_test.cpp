// Generated problems against the Cassandra files in shared/problems (read with our reader).
#include <catch2/catch.hpp>

#include <algorithm>

#include "domain_test_support.hpp"
#include "stdlib/domains/network.hpp"
#include "stdlib/domains/rocksample.hpp"
#include "stdlib/domains/shuttle.hpp"
#include "stdlib/domains/tag.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;
using namespace ppi::domain_tests;

TEST_CASE("tiger equals tiger.95.POMDP", "[domains][cassandra]") {
  CHECK(max_difference(domains::tiger(), read_cassandra_file(problem_file("tiger.95.POMDP"))) < 1e-9);
}

TEST_CASE("network equals network.POMDP, names included", "[domains][cassandra]") {
  CHECK(max_difference(domains::network(), read_cassandra_file(problem_file("network.POMDP"))) < 1e-9);
}

TEST_CASE("shuttle equals shuttle.95.POMDP (which numbers its states and observations)", "[domains][cassandra]") {
  const Pomdp file = read_cassandra_file(problem_file("shuttle.95.POMDP"));
  const Pomdp ours = domains::shuttle();
  CHECK(ours.action_names == std::vector<std::string>{"turn-around", "go-forward", "backup"});
  CHECK(max_difference(with_names_of(ours, file), file) < 1e-9);
}

TEST_CASE("rocksample(4,4) equals RockSample_4_4.pomdp, names included", "[domains][cassandra]") {
  CHECK(max_difference(domains::rocksample(4, 4), read_cassandra_file(problem_file("RockSample_4_4.pomdp"))) < 1e-9);
}

TEST_CASE("tag(sarsop) equals TagAvoid.pomdp, and tag(rule) differs in exactly its 4 irregular rows", "[domains][cassandra]") {
  const Pomdp file = read_cassandra_file(problem_file("TagAvoid.pomdp"));
  const Pomdp sarsop = domains::tag(domains::TagVariant::kSarsop);
  CHECK(max_difference(sarsop, file) < 1e-9);

  const Pomdp rule = domains::tag();
  CHECK((rule.start - file.start).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((rule.R - file.R).cwiseAbs().maxCoeff() < 1e-9);
  for (int a = 0; a < rule.num_actions(); ++a) CHECK(sparse_max_difference(rule.O[a], file.O[a]) < 1e-9);
  // Rows (robot·30 + opponent) where the file departs from the rule, for every move action.
  const std::vector<int> irregular = {19 * 30 + 19, 27 * 30 + 27, 25 * 30 + 23, 27 * 30 + 24};
  for (int a = 0; a < rule.num_actions(); ++a)
    for (int s = 0; s < rule.num_states(); ++s) {
      const double d = sparse_max_difference(TransitionMatrix(rule.T[a].row(s)), TransitionMatrix(file.T[a].row(s)));
      const bool expected = a != 4 && std::find(irregular.begin(), irregular.end(), s) != irregular.end();
      if ((d > 1e-9) != expected) FAIL_CHECK("action " << a << " state " << s << " differs by " << d);
    }
}
