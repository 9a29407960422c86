// Reading the standard Cassandra files in PPI_PROBLEMS_DIR, and the writer round trip.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "runtime/diagnostic.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

namespace {

std::string problem(const std::string& file) { return std::string(PPI_PROBLEMS_DIR) + "/" + file; }

struct Expected {
  const char* file;
  int S, A, Z;
  double discount;
};

// Sizes and discounts from shared/problems/README.md.
const std::vector<Expected> kFiles = {
    {"tiger.95.POMDP", 2, 3, 2, 0.95},         {"tiger.aaai.POMDP", 2, 3, 2, 0.75},
    {"stand-tiger.95.POMDP", 4, 4, 4, 0.95},   {"network.POMDP", 7, 4, 2, 0.95},
    {"shuttle.95.POMDP", 8, 3, 5, 0.95},       {"4x3.95.POMDP", 11, 4, 6, 0.95},
    {"4x4.95.POMDP", 16, 4, 2, 0.95},          {"cheese.95.POMDP", 11, 4, 7, 0.95},
    {"mini-hall2.POMDP", 13, 3, 9, 0.95},      {"paint.95.POMDP", 4, 4, 2, 0.95},
    {"parr95.95.POMDP", 7, 3, 6, 0.95},        {"1d.POMDP", 4, 2, 2, 0.75},
    {"tiger-grid.POMDP", 36, 5, 17, 0.95},     {"hallway.POMDP", 60, 5, 21, 0.95},
    {"hallway2.POMDP", 92, 5, 17, 0.95},       {"TagAvoid.pomdp", 870, 5, 30, 0.95},
    {"RockSample_4_4.pomdp", 257, 9, 2, 0.95},
};

int state(const Pomdp& p, const std::string& name) {
  for (int i = 0; i < p.num_states(); ++i)
    if (p.state_names[static_cast<std::size_t>(i)] == name) return i;
  FAIL("no state " << name);
  return -1;
}

int action(const Pomdp& p, const std::string& name) {
  for (int i = 0; i < p.num_actions(); ++i)
    if (p.action_names[static_cast<std::size_t>(i)] == name) return i;
  FAIL("no action " << name);
  return -1;
}


}  // namespace

TEST_CASE("every Cassandra file in the shared problem set loads with its documented size", "[cassandra]") {
  // Guard against a new file being added without a row here (the .pomdpx one is XML, not Cassandra).
  int on_disk = 0;
  for (const auto& entry : std::filesystem::directory_iterator(PPI_PROBLEMS_DIR)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".POMDP" || ext == ".pomdp") ++on_disk;
  }
  CHECK(on_disk == static_cast<int>(kFiles.size()));

  for (const auto& f : kFiles) {
    INFO(f.file);
    Pomdp p;
    REQUIRE_NOTHROW(p = read_cassandra_file(problem(f.file)));
    CHECK(p.num_states() == f.S);
    CHECK(p.num_actions() == f.A);
    CHECK(p.num_observations() == f.Z);
    CHECK(p.discount == f.discount);
    CHECK_NOTHROW(p.validate(1e-12));
    for (int a = 0; a < p.num_actions(); ++a) {
      const Eigen::VectorXd t = p.T[static_cast<std::size_t>(a)] * Eigen::VectorXd::Ones(f.S);
      const Eigen::VectorXd o = p.O[static_cast<std::size_t>(a)] * Eigen::VectorXd::Ones(f.Z);
      CHECK((t.array() - 1.0).abs().maxCoeff() < 1e-12);
      CHECK((o.array() - 1.0).abs().maxCoeff() < 1e-12);
    }
    CHECK(std::abs(p.start.sum() - 1.0) < 1e-12);
  }
}

TEST_CASE("tiger.95.POMDP is the built-in tiger", "[cassandra]") {
  const Pomdp p = read_cassandra_file(problem("tiger.95.POMDP"));
  CHECK(max_difference(p, domains::tiger()) < 1e-12);
  const Pomdp aaai = read_cassandra_file(problem("tiger.aaai.POMDP"));
  CHECK(max_difference(aaai, domains::tiger(0.85, 0.75)) < 1e-12);  // no start: → uniform
}

TEST_CASE("count-only declarations name entities by their index", "[cassandra]") {
  const Pomdp p = read_cassandra_file(problem("hallway.POMDP"));
  REQUIRE(p.state_names.size() == 60);
  CHECK(p.state_names.front() == "0");
  CHECK(p.state_names.back() == "59");
  CHECK(p.action_names == std::vector<std::string>{"0", "1", "2", "3", "4"});
  CHECK(p.observation_names.back() == "20");
}

TEST_CASE("hallway's +1 for entering a goal state is reduced to R(s,a) by expectation", "[cassandra]") {
  const Pomdp p = read_cassandra_file(problem("hallway.POMDP"));
  // R: * : * : g : * 1 for the goal states g = 56..59, so R(s,a) = Σ_g T(s,a,g).
  int positive = 0;
  for (int a = 0; a < p.num_actions(); ++a)
    for (int s = 0; s < p.num_states(); ++s) {
      double into_goal = 0.0;
      for (int g = 56; g < 60; ++g) into_goal += p.T[static_cast<std::size_t>(a)].coeff(s, g);
      CHECK(p.R(s, a) == Approx(into_goal).margin(1e-15));
      if (into_goal > 0) ++positive;
    }
  CHECK(positive > 0);
  // The goal states themselves reset to the start distribution, which has no mass on the goals.
  CHECK(p.R(56, 0) == 0.0);
  CHECK(p.start[56] == 0.0);
  CHECK(p.T[0].coeff(56, 0) == Approx(0.017865).epsilon(1e-6));
}

TEST_CASE("network.POMDP's values on the line after their tag parse", "[cassandra]") {
  const Pomdp p = read_cassandra_file(problem("network.POMDP"));
  const int unrestrict = action(p, "unrestrict");
  CHECK(p.T[static_cast<std::size_t>(unrestrict)].coeff(state(p, "s000"), state(p, "s000")) == 0.5);
  CHECK(p.T[static_cast<std::size_t>(unrestrict)].coeff(state(p, "s000"), state(p, "s020")) == 0.3);
  // No start: line (it is commented out) → uniform.
  CHECK(p.start.isApproxToConstant(1.0 / 7, 1e-15));
  CHECK(p.R.allFinite());
  CHECK(p.R.cwiseAbs().maxCoeff() > 0);
}

TEST_CASE("parr95's start include: puts all mass on the included state", "[cassandra]") {
  const Pomdp p = read_cassandra_file(problem("parr95.95.POMDP"));
  const int I = state(p, "I");
  CHECK(p.start[I] == 1.0);
  CHECK(p.start.sum() == 1.0);
  // R: * : plus1 : * : * 2.0
  CHECK(p.R(state(p, "plus1"), action(p, "a")) == 2.0);
  CHECK(p.R(state(p, "minus1"), action(p, "c")) == 0.0);
  CHECK(p.T[static_cast<std::size_t>(action(p, "b"))].coeff(I, state(p, "hi-A")) == 0.5);
}

TEST_CASE("TagAvoid's later entries override earlier ones", "[cassandra]") {
  const Pomdp p = read_cassandra_file(problem("TagAvoid.pomdp"));
  const auto& north = p.T[static_cast<std::size_t>(action(p, "North"))];
  const auto& catch_ = p.T[static_cast<std::size_t>(action(p, "Catch"))];
  // T: * : s5 : s5 1.0, then T: North : s5 : s5 0.0 and the opponent's moves.
  CHECK(north.coeff(state(p, "s5"), state(p, "s5")) == 0.0);
  CHECK(north.coeff(state(p, "s5"), state(p, "s305")) == 0.4);
  CHECK(north.coeff(state(p, "s5"), state(p, "s306")) == 0.4);
  CHECK(north.coeff(state(p, "s5"), state(p, "s315")) == 0.2);
  CHECK(north.row(state(p, "s5")).nonZeros() == 3);
  // A failed Catch keeps the T: * : s : s 1.0 default; a successful one moves to tagged.
  CHECK(catch_.coeff(state(p, "s1"), state(p, "s1")) == 1.0);
  CHECK(catch_.coeff(state(p, "s0"), state(p, "s0")) == 0.0);
  CHECK(catch_.coeff(state(p, "s0"), state(p, "s29")) == 1.0);
  // R: Catch : * : * : * -10, then R: Catch : s0 : * : * 10 and R: Catch : s29 : * : * 0.
  const int c = action(p, "Catch");
  CHECK(p.R(state(p, "s1"), c) == -10.0);
  CHECK(p.R(state(p, "s0"), c) == 10.0);
  CHECK(p.R(state(p, "s29"), c) == 0.0);
  CHECK(p.R(state(p, "s29"), action(p, "North")) == -1.0);
  // Start: uniform 1/841 over the non-tagged states, given as 0.00118906 (renormalised).
  CHECK(p.start[state(p, "s0")] == Approx(1.0 / 841).epsilon(1e-6));
  CHECK(p.start[state(p, "s29")] == 0.0);
  // O: * : * : * 0.0 then one observation per state.
  for (int a = 0; a < p.num_actions(); ++a) CHECK(p.O[static_cast<std::size_t>(a)].nonZeros() == 870);
}

TEST_CASE("writer round trip is exact for every shared problem file", "[cassandra]") {
  for (const auto& f : kFiles) {
    INFO(f.file);
    const Pomdp p = read_cassandra_file(problem(f.file));
    const std::string text = to_cassandra(p);
    Pomdp q;
    REQUIRE_NOTHROW(q = read_cassandra(text, std::string(f.file) + " (written)"));
    CHECK(max_difference(p, q) == 0.0);
    CHECK(q.state_names == p.state_names);
    CHECK(q.action_names == p.action_names);
    CHECK(q.observation_names == p.observation_names);
    // Writing is canonical: a second round gives the same text.
    CHECK(to_cassandra(q) == text);
  }
}

TEST_CASE("writer output is canonical and readable", "[cassandra]") {
  const Pomdp tiger = read_cassandra_file(problem("tiger.95.POMDP"));
  const std::string text = to_cassandra(tiger);
  CHECK_THAT(text, Catch::Contains("discount: 0.95\nvalues: reward\nstates: tiger-left tiger-right\n"));
  CHECK_THAT(text, Catch::Contains("start:\n0.5 0.5\n"));
  CHECK_THAT(text, Catch::Contains("T: listen\nidentity\n"));
  CHECK_THAT(text, Catch::Contains("T: open-left\nuniform\n"));
  CHECK_THAT(text, Catch::Contains("O: listen\n0.85 0.15\n0.15 0.85\n"));
  CHECK_THAT(text, Catch::Contains("R: open-left : tiger-left : * : * -100\n"));
  CHECK(max_difference(read_cassandra(text, "tiger"), tiger) == 0.0);
}

TEST_CASE("writer round trip is exact for awkward doubles and numbered names", "[cassandra]") {
  Pomdp p;
  p.state_names = {"0", "1", "2"};
  p.action_names = {"go"};
  p.observation_names = {"0", "1"};
  p.discount = 0.1 + 0.2;  // 0.30000000000000004
  Eigen::MatrixXd t(3, 3);
  t << 1.0 / 3, 1.0 / 3, 1.0 / 3,  //
      0.1, 0.2, 0.7,               //
      1e-300, 0.0, 1.0 - 1e-300;
  Eigen::MatrixXd o(3, 2);
  o << 0.123456789012345678, 1 - 0.123456789012345678, 1, 0, 0, 1;
  p.T = {sparse_rows(t)};
  p.O = {sparse_cols(o)};
  p.R.resize(3, 1);
  p.R << -1e-17, 123456789.123456789, 0.0;
  p.start = Eigen::Vector3d(0.2, 0.3, 0.5);
  REQUIRE_NOTHROW(p.validate());
  const std::string text = to_cassandra(p);
  CHECK_THAT(text, Catch::Contains("states: 3\n"));
  const Pomdp q = read_cassandra(text, "awkward");
  CHECK(max_difference(p, q) == 0.0);
  CHECK(q.discount == p.discount);
}

TEST_CASE("writer refuses names the format cannot hold", "[cassandra]") {
  Pomdp p = domains::tiger();
  p.state_names[0] = "tiger left";
  CHECK_THROWS_AS(to_cassandra(p), std::invalid_argument);
  p.state_names[0] = "uniform";
  CHECK_THROWS_AS(to_cassandra(p), std::invalid_argument);
  p.state_names[0] = "tiger-right";
  CHECK_THROWS_AS(to_cassandra(p), std::invalid_argument);
}

TEST_CASE("read_cassandra_file reports a missing file as a usage error", "[cassandra]") {
  CHECK_THROWS_AS(read_cassandra_file(problem("no-such-file.POMDP")), UsageError);
  CHECK_THROWS_AS(read_cassandra_file(PPI_PROBLEMS_DIR), UsageError);
}
