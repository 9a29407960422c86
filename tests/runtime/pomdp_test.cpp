#include <catch2/catch.hpp>

#include "runtime/pomdp.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

TEST_CASE("the built-in tiger satisfies every invariant", "[pomdp]") {
  const Pomdp p = domains::tiger();
  REQUIRE_NOTHROW(p.validate());
  for (int a = 0; a < p.num_actions(); ++a) {
    const Eigen::VectorXd t = p.T[a] * Eigen::VectorXd::Ones(p.num_states());
    const Eigen::VectorXd o = Eigen::MatrixXd(p.O[a]).rowwise().sum();
    CHECK(t.isApproxToConstant(1.0, 1e-12));
    CHECK(o.isApproxToConstant(1.0, 1e-12));
  }
  CHECK(max_difference(p, p) == 0.0);
}

TEST_CASE("validate names the broken invariant", "[pomdp]") {
  Pomdp p = domains::tiger();
  SECTION("a row that does not sum to one") {
    Eigen::MatrixXd t(2, 2);
    t << 0.5, 0.4, 0, 1;
    p.T[0] = sparse_rows(t);
    CHECK_THROWS_WITH(p.validate(), Catch::Contains("T[listen] row 0 sums to 0.9"));
  }
  SECTION("a negative probability") {
    Eigen::MatrixXd o(2, 2);
    o << 1.1, -0.1, 0, 1;
    p.O[1] = sparse_cols(o);
    CHECK_THROWS_WITH(p.validate(), Catch::Contains("O[open-left] has entry -0.1"));
  }
  SECTION("NaN reward") {
    p.R(0, 0) = std::nan("");
    CHECK_THROWS_WITH(p.validate(), Catch::Contains("non-finite"));
  }
  SECTION("discount out of range") {
    p.discount = 1.5;
    CHECK_THROWS_WITH(p.validate(), Catch::Contains("discount 1.5 is outside [0, 1]"));
  }
  SECTION("start belief") {
    p.start = Eigen::Vector2d(0.7, 0.7);
    CHECK_THROWS_WITH(p.validate(), Catch::Contains("start belief"));
  }
}

TEST_CASE("max_difference sees every component", "[pomdp]") {
  const Pomdp a = domains::tiger();
  Pomdp b = a;
  b.R(1, 2) += 0.25;
  CHECK(max_difference(a, b) == Approx(0.25));
  b = a;
  b.action_names[0] = "hear";
  CHECK(std::isinf(max_difference(a, b)));
  CHECK(max_difference(a, domains::tiger(0.8)) == Approx(0.05));
}
