#include "inference/planning/lp_solver.hpp"

#include <catch2/catch.hpp>
#include <vector>

#include "runtime/diagnostic.hpp"
#include "runtime/rng.hpp"

using namespace ppi;

namespace {

// max x + y  s.t.  x + 2y ≤ 4,  3x + y ≤ 6,  x, y ≥ 0:  optimum (1.6, 1.2), value 2.8, duals (0.4, 0.2).
LpProblem small_max() {
  LpProblem lp;
  lp.sense = LpSense::maximize;
  const int x = lp.add_column(1.0), y = lp.add_column(1.0);
  const int r0 = lp.add_row(-kLpInfinity, 4.0), r1 = lp.add_row(-kLpInfinity, 6.0);
  lp.add_entry(r0, x, 1.0);
  lp.add_entry(r0, y, 2.0);
  lp.add_entry(r1, x, 3.0);
  lp.add_entry(r1, y, 1.0);
  return lp;
}

// A BPI-shaped LP: max ε s.t. ε − Σ_j G(s, j) c_j ≤ −v_s, Σ c = 1, c ≥ 0 (always feasible, bounded).
LpProblem bpi_shaped(Rng& rng, int S, int J) {
  LpProblem lp;
  lp.add_column(1.0, -kLpInfinity, kLpInfinity);
  for (int j = 0; j < J; ++j) lp.add_column(0.0);
  for (int s = 0; s < S; ++s) {
    const int r = lp.add_row(-kLpInfinity, -10 * uniform01(rng));
    lp.add_entry(r, 0, 1.0);
    for (int j = 0; j < J; ++j)
      if (uniform01(rng) < 0.7) lp.add_entry(r, 1 + j, -10 * uniform01(rng));
  }
  const int r = lp.add_row(1.0, 1.0);
  for (int j = 0; j < J; ++j) lp.add_entry(r, 1 + j, 1.0);
  return lp;
}

}  // namespace

TEST_CASE("LP: a small maximisation with known optimum and duals", "[lp]") {
  ClpLpSolver clp;
  const LpSolution sol = clp.solve(small_max());
  REQUIRE(sol.ok());
  CHECK(sol.message == "optimal");
  CHECK(sol.objective == Approx(2.8).epsilon(1e-12));
  CHECK(sol.x[0] == Approx(1.6).epsilon(1e-12));
  CHECK(sol.x[1] == Approx(1.2).epsilon(1e-12));
  CHECK(sol.row_duals[0] == Approx(0.4).epsilon(1e-12));  // ∂ objective / ∂ (row bound)
  CHECK(sol.row_duals[1] == Approx(0.2).epsilon(1e-12));
}

TEST_CASE("LP: a minimisation with ≥ and = rows, free and bounded columns", "[lp]") {
  // min 2x + 3y  s.t.  x + y ≥ 4,  x − y = 1:  (2.5, 1.5), value 9.5; obj = (5 b1 − b2)/2.
  LpProblem lp;
  lp.sense = LpSense::minimize;
  const int x = lp.add_column(2.0, -kLpInfinity, kLpInfinity), y = lp.add_column(3.0, -kLpInfinity, kLpInfinity);
  const int r0 = lp.add_row(4.0, kLpInfinity), r1 = lp.add_row(1.0, 1.0);
  lp.add_entry(r0, x, 1.0);
  lp.add_entry(r0, y, 1.0);
  lp.add_entry(r1, x, 1.0);
  lp.add_entry(r1, y, -1.0);
  ClpLpSolver clp;
  LpSolution sol = clp.solve(lp);
  REQUIRE(sol.ok());
  CHECK(sol.objective == Approx(9.5).epsilon(1e-12));
  CHECK(sol.x[0] == Approx(2.5).epsilon(1e-12));
  CHECK(sol.x[1] == Approx(1.5).epsilon(1e-12));
  CHECK(sol.row_duals[0] == Approx(2.5).epsilon(1e-12));
  CHECK(sol.row_duals[1] == Approx(-0.5).epsilon(1e-12));
  // A column upper bound that binds: y ≤ 1 forces x ≥ 3 (x + y ≥ 4) but x − y = 1 then fails.
  lp.col_upper[1] = 1.0;
  sol = clp.solve(lp);
  CHECK(sol.status == LpStatus::infeasible);
  // Relax the equality to x − y ≤ 2: (3, 1), value 9.
  lp.row_lower[1] = -kLpInfinity;
  lp.row_upper[1] = 2.0;
  sol = clp.solve(lp);
  REQUIRE(sol.ok());
  CHECK(sol.objective == Approx(9.0).epsilon(1e-12));
  // Repeated entries are summed: 0.5x + 0.5x is x.
  LpProblem dup = small_max();
  dup.entries[0].value = 0.5;
  dup.add_entry(0, 0, 0.5);
  CHECK(clp.solve(dup).objective == Approx(2.8).epsilon(1e-12));
}

TEST_CASE("LP: infeasible and unbounded problems are reported clearly", "[lp]") {
  ClpLpSolver clp;
  LpProblem infeasible;
  const int x = infeasible.add_column(1.0);  // x ≥ 0
  const int r = infeasible.add_row(-kLpInfinity, -1.0);
  infeasible.add_entry(r, x, 1.0);  // x ≤ −1
  const LpSolution a = clp.solve(infeasible);
  CHECK(a.status == LpStatus::infeasible);
  CHECK_FALSE(a.ok());
  CHECK(to_string(a.status) == "infeasible");

  LpProblem unbounded;  // max x  s.t.  x − y ≤ 1,  x, y ≥ 0
  unbounded.add_column(1.0);
  unbounded.add_column(0.0);
  unbounded.add_row(-kLpInfinity, 1.0);
  unbounded.add_entry(0, 0, 1.0);
  unbounded.add_entry(0, 1, -1.0);
  const LpSolution b = clp.solve(unbounded);
  CHECK(b.status == LpStatus::unbounded);
  CHECK(b.message.find("unbounded") != std::string::npos);
  CHECK(to_string(b.status) == "unbounded");
  // Unbounded below as a minimisation.
  unbounded.sense = LpSense::minimize;
  unbounded.objective = {-1.0, 0.0};
  CHECK(clp.solve(unbounded).status == LpStatus::unbounded);
}

TEST_CASE("LP: malformed problems throw, unknown backends are usage errors", "[lp]") {
  ClpLpSolver clp;
  LpProblem lp = small_max();
  lp.add_entry(5, 0, 1.0);
  CHECK_THROWS_WITH(clp.solve(lp), Catch::Contains("entry (5, 0) is outside the 2x2 matrix"));
  lp = small_max();
  lp.col_lower[1] = 3;
  lp.col_upper[1] = 2;
  CHECK_THROWS_WITH(clp.solve(lp), Catch::Contains("column 1 has bounds [3, 2]"));
  CHECK_THROWS_WITH(clp.solve(LpProblem{}), Catch::Contains("no columns"));
  CHECK_THROWS_WITH(make_lp_solver("glpk"), Catch::Contains("unknown LP solver 'glpk' (available: clp)"));
  CHECK_THROWS_AS(make_lp_solver("glpk"), UsageError);
  CHECK(make_lp_solver()->name() == "clp");
}

TEST_CASE("LP: warm-started series agree with fresh solves", "[lp]") {
  Rng rng = make_rng(17);
  ClpLpSolver warm, cold;
  // The base-class path (copy + solve) must agree too.
  struct Plain : LpSolver {
    ClpLpSolver inner;
    LpSolution solve(const LpProblem& p) override { return inner.solve(p); }
    std::string name() const override { return "plain"; }
  } plain;
  for (int rep = 0; rep < 20; ++rep) {
    LpProblem lp = bpi_shaped(rng, 8, 30);
    warm.load(lp);
    plain.load(lp);
    for (int k = 0; k < 10; ++k) {
      for (int s = 0; s < 8; ++s) lp.row_upper[static_cast<std::size_t>(s)] = -10 * uniform01(rng);
      const LpSolution a = warm.solve_loaded(lp.row_lower, lp.row_upper);
      const LpSolution b = cold.solve(lp);
      const LpSolution c = plain.solve_loaded(lp.row_lower, lp.row_upper);
      REQUIRE(a.ok());
      REQUIRE(b.ok());
      REQUIRE(c.ok());
      CHECK(a.objective == Approx(b.objective).margin(1e-9));
      CHECK(c.objective == Approx(b.objective).margin(1e-9));
      // The duals of the value rows of a BPI-shaped LP form a distribution (the tangent belief).
      CHECK(a.row_duals.head(8).sum() == Approx(1.0).margin(1e-9));
      CHECK(a.row_duals.head(8).minCoeff() >= -1e-9);
    }
  }
  CHECK_THROWS_AS(warm.solve_loaded({0.0}, {1.0}), std::invalid_argument);
}

TEST_CASE("LP: columns added to a loaded problem (column generation)", "[lp]") {
  // Start from max x + y with only x; add y: the optimum moves from 2 (x ≤ 2 from 3x ≤ 6) to 2.8.
  LpProblem lp;
  lp.add_column(1.0);
  lp.add_row(-kLpInfinity, 4.0);
  lp.add_row(-kLpInfinity, 6.0);
  lp.add_entry(0, 0, 1.0);
  lp.add_entry(1, 0, 3.0);
  ClpLpSolver clp;
  struct Plain : LpSolver {
    ClpLpSolver inner;
    LpSolution solve(const LpProblem& p) override { return inner.solve(p); }
    std::string name() const override { return "plain"; }
  } plain;
  for (LpSolver* s : std::vector<LpSolver*>{&clp, &plain}) {
    s->load(lp);
    LpSolution sol = s->solve_loaded(lp.row_lower, lp.row_upper);
    REQUIRE(sol.ok());
    CHECK(sol.objective == Approx(2.0).epsilon(1e-12));
    LpColumn y;
    y.cost = 1.0;
    y.entries = {{0, 2.0}, {1, 1.0}};
    s->add_loaded_columns({y});
    sol = s->solve_loaded(lp.row_lower, lp.row_upper);
    REQUIRE(sol.ok());
    CHECK(sol.x.size() == 2);
    CHECK(sol.objective == Approx(2.8).epsilon(1e-12));
    CHECK(sol.x[1] == Approx(1.2).epsilon(1e-12));
  }
  LpColumn bad;
  bad.entries = {{7, 1.0}};
  CHECK_THROWS_AS(clp.add_loaded_columns({bad}), std::invalid_argument);
}
