// The accepted .POMDP syntax, one feature at a time, on small inline texts.
#include <catch2/catch.hpp>

#include <string>

#include "runtime/diagnostic.hpp"
#include "stdlib/cassandra.hpp"

using namespace ppi;

namespace {

Pomdp read(const std::string& text) { return read_cassandra(text, "inline.POMDP"); }

// Two states a b, one action go, two observations x y; T and O filled in by each test.
const std::string kHead =
    "discount: 0.9\n"
    "values: reward\n"
    "states: a b\n"
    "actions: go\n"
    "observations: x y\n";
const std::string kIdentity = "T: go identity\nO: go uniform\n";

}  // namespace

TEST_CASE("numbers in every usual form", "[cassandra]") {
  const Pomdp p = read(
      "discount: .5 values: reward states: 3 actions: 1 observations: 1\n"
      "T: 0\n"
      "1 0 0\n"
      ".25 .75 0\n"
      "5e-1 +0.5 0.\n"
      "O: 0 uniform\n"
      "R: 0 : 0 : * : * -2\n"
      "R: 0 : 1 : * : * 1e-3\n"
      "R: 0 : 2 : * : * 1E2\n");
  CHECK(p.discount == 0.5);
  CHECK(p.T[0].coeff(1, 0) == 0.25);
  CHECK(p.T[0].coeff(2, 0) == 0.5);
  CHECK(p.T[0].coeff(2, 1) == 0.5);
  CHECK(p.R(0, 0) == -2.0);
  CHECK(p.R(1, 0) == 0.001);
  CHECK(p.R(2, 0) == 100.0);
  // Too small for a double reads as 0; denormals are kept.
  CHECK(read("discount: 1e-400 values: reward states: 1 actions: 1 observations: 1 T: 0 identity O: 0 uniform")
            .discount == 0.0);
  CHECK(read("discount: 1e-310 values: reward states: 1 actions: 1 observations: 1 T: 0 identity O: 0 uniform")
            .discount == 1e-310);
}

TEST_CASE("comments, line breaks and spacing are free", "[cassandra]") {
  const Pomdp p = read(
      "# leading comment\n"
      "discount:0.9#no space before the comment\n"
      "values : reward\n"
      "states:\n  a\n  b   # two states\n"
      "actions: go observations: x y\n"
      "T:go:a:a\n1.0\nT : go : b\n\n0\n1\n"
      "O: go\r\n0.5 0.5\r\n0.5 0.5\r\n"
      "R: go : a : * : *\n  7\n");
  CHECK(p.state_names == std::vector<std::string>{"a", "b"});
  CHECK(p.T[0].coeff(0, 0) == 1.0);
  CHECK(p.T[0].coeff(1, 1) == 1.0);
  CHECK(p.R(0, 0) == 7.0);
  CHECK(p.R(1, 0) == 0.0);
}

TEST_CASE("count-only declarations name entities \"0\", \"1\", ... and accept indices", "[cassandra]") {
  const Pomdp p = read(
      "discount: 0.9 values: reward states: 3 actions: 2 observations: 2\n"
      "T: * identity T: 1 : 0 : 2 1 T: 1 : 0 : 0 0\n"
      "O: * uniform\n");
  CHECK(p.state_names == std::vector<std::string>{"0", "1", "2"});
  CHECK(p.action_names == std::vector<std::string>{"0", "1"});
  CHECK(p.observation_names == std::vector<std::string>{"0", "1"});
  CHECK(p.T[1].coeff(0, 2) == 1.0);
  CHECK(p.T[1].coeff(0, 0) == 0.0);
  CHECK(p.T[0].coeff(0, 0) == 1.0);
  // Names can be used by index too, and a count may be followed by exactly that many names.
  const Pomdp q = read(
      "discount: 0.9 values: reward states: 2 a b actions: go observations: x y\n"
      "T: 0 : 1 : 0 1 T: go : a : 1 1 O: 0 : * : 1 1\n");
  CHECK(q.state_names == std::vector<std::string>{"a", "b"});
  CHECK(q.T[0].coeff(1, 0) == 1.0);
  CHECK(q.T[0].coeff(0, 1) == 1.0);
  CHECK(q.O[0].coeff(0, 1) == 1.0);
  CHECK(q.O[0].coeff(1, 1) == 1.0);
}

TEST_CASE("start: every form", "[cassandra]") {
  const auto start_of = [](const std::string& start) {
    return read("discount: 0.9 values: reward states: a b c d actions: go observations: x\n" + start +
                "\nT: go identity O: go uniform\n")
        .start;
  };
  CHECK(start_of("") == Eigen::Vector4d::Constant(0.25));
  CHECK(start_of("start: uniform") == Eigen::Vector4d::Constant(0.25));
  CHECK(start_of("start: 0.1 0.2 0.3 0.4") == Eigen::Vector4d(0.1, 0.2, 0.3, 0.4));
  CHECK(start_of("start:\n0 0 1 0") == Eigen::Vector4d(0, 0, 1, 0));
  CHECK(start_of("start: c") == Eigen::Vector4d(0, 0, 1, 0));
  CHECK(start_of("start: 3") == Eigen::Vector4d(0, 0, 0, 1));  // a lone whole number is a state index
  CHECK(start_of("start include: a c") == Eigen::Vector4d(0.5, 0, 0.5, 0));
  CHECK(start_of("start include: 1") == Eigen::Vector4d(0, 1, 0, 0));
  CHECK(start_of("start exclude: a") == Eigen::Vector4d(0, 1.0 / 3, 1.0 / 3, 1.0 / 3));
  // Within 1e-5 of 1 is renormalised; within 1e-9 it is kept exactly.
  const Eigen::Vector4d b = start_of("start: 0.333333 0.333333 0.333333 0");
  CHECK(b.sum() == Approx(1.0).epsilon(1e-15));
  CHECK(b[0] == Approx(1.0 / 3).epsilon(1e-15));
  CHECK(start_of("start: 0.1 0.2 0.3 0.4000000001")[3] == 0.4000000001);
}

TEST_CASE("T: single entries, rows, matrices, identity, uniform and reset", "[cassandra]") {
  const Pomdp p = read(
      "discount: 0.9 values: reward states: a b c actions: m n r observations: x\n"
      "start: 0.2 0.3 0.5\n"
      "T: m\n0 1 0\n0 0 1\n1 0 0\n"
      "T: n uniform\n"
      "T: n : b\n0.5 0 0.5\n"  // a row overrides part of a matrix
      "T: r identity\n"
      "T: r : c reset\n"  // reset: the row becomes the start distribution
      "O: * uniform\n");
  CHECK(p.T[0].coeff(0, 1) == 1.0);
  CHECK(p.T[0].coeff(2, 0) == 1.0);
  CHECK(p.T[1].coeff(0, 2) == 1.0 / 3);
  CHECK(p.T[1].coeff(1, 0) == 0.5);
  CHECK(p.T[1].coeff(1, 1) == 0.0);
  CHECK(p.T[1].nonZeros() == 3 + 2 + 3);
  CHECK(p.T[2].coeff(1, 1) == 1.0);
  CHECK(p.T[2].coeff(2, 0) == 0.2);
  CHECK(p.T[2].coeff(2, 2) == 0.5);
}

TEST_CASE("wildcards in every position, and later entries override earlier ones", "[cassandra]") {
  const Pomdp p = read(kHead +
                       "T: * : * : * 0.5\n"  // every row 0.5 0.5
                       "T: go : a : * 0\n"   // clears row a ...
                       "T: go : a : b 1\n"   // ... and refills it
                       "T: * : b : a 0.25 T: * : b : b 0.75\n"
                       "O: * : * : * 0.0\n"
                       "O: go : * : y 1\n"
                       "O: * : b : x 0.5 O: go : b : y 0.5\n"
                       "R: * : * : * : * 3\n"
                       "R: go : b : * : * 4\n");
  CHECK(p.T[0].coeff(0, 0) == 0.0);
  CHECK(p.T[0].coeff(0, 1) == 1.0);
  CHECK(p.T[0].coeff(1, 0) == 0.25);
  CHECK(p.T[0].coeff(1, 1) == 0.75);
  CHECK(p.T[0].nonZeros() == 3);  // zeros written by entries are not stored
  CHECK(p.O[0].coeff(0, 0) == 0.0);
  CHECK(p.O[0].coeff(0, 1) == 1.0);
  CHECK(p.O[0].coeff(1, 0) == 0.5);
  CHECK(p.O[0].coeff(1, 1) == 0.5);
  CHECK(p.R(0, 0) == 3.0);
  CHECK(p.R(1, 0) == 4.0);
  // A wildcard column with a nonzero value fills the whole row.
  CHECK(read(kHead + "T: go : * : * 0.5 O: go : a : * 0.5 O: go : b uniform").T[0].coeff(1, 0) == 0.5);
}

TEST_CASE("O: single entries, rows and matrices", "[cassandra]") {
  const Pomdp p = read(kHead + "T: go identity\n" +
                       "O: go\n0.1 0.9\n0.2 0.8\n"
                       "O: go : b\n0.3 0.7\n"
                       "O: go : a : y 0.6 O: go : a : x 0.4\n");
  CHECK(p.O[0].coeff(0, 0) == 0.4);
  CHECK(p.O[0].coeff(0, 1) == 0.6);
  CHECK(p.O[0].coeff(1, 0) == 0.3);
  CHECK(p.O[0].coeff(1, 1) == 0.7);
}

TEST_CASE("rows within 1e-5 of summing to 1 are renormalised", "[cassandra]") {
  const Pomdp p = read(
      "discount: 0.9 values: reward states: 3 actions: 1 observations: 1\n"
      "T: 0 : 0\n0.333333 0.333333 0.333333\n"
      "T: 0 : 1\n0.1 0.2 0.7\n"       // sums to 1 up to rounding: kept exactly
      "T: 0 : 2\n0.5 0.5 0.000009\n"  // 1.000009: renormalised
      "O: 0 uniform\n");
  const Eigen::VectorXd sums = p.T[0] * Eigen::VectorXd::Ones(3);
  CHECK(sums[0] == Approx(1.0).epsilon(1e-15));
  CHECK(p.T[0].coeff(0, 0) == Approx(1.0 / 3).epsilon(1e-15));
  CHECK(p.T[0].coeff(1, 0) == 0.1);
  CHECK(p.T[0].coeff(1, 2) == 0.7);
  CHECK(p.T[0].coeff(2, 0) == Approx(0.5 / 1.000009).epsilon(1e-15));
}

TEST_CASE("R(s,a,s',o) is reduced to R(s,a) by expectation over T and O", "[cassandra]") {
  // T(a→a) = .25, T(a→b) = .75, T(b→b) = 1; O(a→x) = 1, O(b→x) = O(b→y) = .5.
  const std::string model = kHead +
                            "T: go : a\n0.25 0.75\nT: go : b\n0 1\n"
                            "O: go : a\n1 0\nO: go : b\n0.5 0.5\n";
  SECTION("single entries with wildcards; the latest matching entry wins") {
    const Pomdp p = read(model +
                         "R: * : * : * : * 1\n"
                         "R: go : * : b : * 4\n"
                         "R: go : a : b : y 10\n");
    // R(a) = .25·1 + .75·(.5·4 + .5·10);  R(b) = 1·(.5·4 + .5·4)
    CHECK(p.R(0, 0) == Approx(0.25 * 1 + 0.75 * (0.5 * 4 + 0.5 * 10)).epsilon(1e-15));
    CHECK(p.R(1, 0) == Approx(4.0).epsilon(1e-15));
  }
  SECTION("an earlier specific entry is overridden by a later wildcard") {
    const Pomdp p = read(model + "R: go : a : b : y 10\nR: * : * : b : * 4\n");
    CHECK(p.R(0, 0) == Approx(0.75 * 4).epsilon(1e-15));
  }
  SECTION("a row over observations and a matrix over (s', o)") {
    const Pomdp p = read(model +
                         "R: go : b : b\n1 2\n"
                         "R: go : a\n0 0\n3 5\n");
    CHECK(p.R(1, 0) == Approx(0.5 * 1 + 0.5 * 2).epsilon(1e-15));
    CHECK(p.R(0, 0) == Approx(0.75 * (0.5 * 3 + 0.5 * 5)).epsilon(1e-15));
  }
  SECTION("values: cost negates") {
    std::string cost = model + "R: * : a : * : * 2\nR: go : b : * : y 6\n";
    cost.replace(cost.find("values: reward"), 14, "values: cost");
    const Pomdp p = read(cost);
    CHECK(p.R(0, 0) == -2.0);
    CHECK(p.R(1, 0) == Approx(-0.5 * 6).epsilon(1e-15));
  }
  SECTION("no R entries: all zero") { CHECK(read(model).R.isZero(0.0)); }
}

TEST_CASE("network.POMDP style: each value on the line after its tag", "[cassandra]") {
  const Pomdp p = read(kHead +
                       "T: go : a : a\n 0.5\nT: go : a : b\n 0.5\nT: go : b : b\n 1.0\n"
                       "O: go : * : x\n 1.0\n"
                       "R: go : a : * : *\n -3.5\n");
  CHECK(p.T[0].coeff(0, 1) == 0.5);
  CHECK(p.R(0, 0) == -3.5);
}

TEST_CASE("a model using every feature round-trips through the writer", "[cassandra]") {
  const Pomdp p = read(
      "discount: 0.9 values: cost states: a b c actions: 2 observations: x y\n"
      "start exclude: b\n"
      "T: * : * reset\n"
      "T: 1 : b\n0 0 1\n"
      "O: 0 : * : x 0.3 O: 0 : * : y 0.7 O: 1 uniform\n"
      "R: 0 : a : * : x 2\n");
  CHECK(p.start == Eigen::Vector3d(0.5, 0, 0.5));
  CHECK(p.T[0].coeff(1, 2) == 0.5);
  CHECK(p.T[1].coeff(1, 2) == 1.0);
  CHECK(p.R(0, 0) == Approx(-0.3 * 2).epsilon(1e-15));
  const std::string text = to_cassandra(p);
  CHECK_THAT(text, Catch::Contains("values: reward\n"));
  CHECK_THAT(text, Catch::Contains("actions: 2\n"));
  const Pomdp q = read_cassandra(text, "written");
  CHECK(max_difference(p, q) == 0.0);
  CHECK(q.action_names == p.action_names);
}
