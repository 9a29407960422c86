#include <catch2/catch.hpp>

#include "domain_test_support.hpp"
#include "stdlib/domains/hallway.hpp"

using namespace ppi;
using namespace ppi::domain_tests;

namespace {

/// Compares a generated hallway with its Cassandra file: everything equal except the values the
/// file rounded to 6 decimals: start and the goal rows' restart distribution (whose first entry
/// takes the rounding remainder, hence `restart_tolerance`) and wall sensing.
void check_against_file(const Pomdp& generated, const std::string& file_name, int first_goal_state,
                        double restart_tolerance) {
  const Pomdp file = read_cassandra_file(problem_file(file_name));
  const Pomdp ours = with_names_of(generated, file);
  const int S = ours.num_states();
  CHECK(ours.discount == file.discount);
  CHECK((ours.start - file.start).cwiseAbs().maxCoeff() < restart_tolerance);
  for (int a = 0; a < ours.num_actions(); ++a) {
    INFO("action " << a);
    for (int s = 0; s < S; ++s) {
      const TransitionMatrix row_ours = ours.T[a].row(s), row_file = file.T[a].row(s);
      const double d = sparse_max_difference(row_ours, row_file);
      // Away from the goal (which restarts from b0) transitions are equal, pattern included.
      if (s < first_goal_state) {
        if (d >= 1e-9) FAIL_CHECK("state " << s << " differs by " << d);
      } else {
        CHECK(d < restart_tolerance);
      }
    }
    // Same observation pattern; values within the file's rounding.
    CHECK(sparse_max_difference(ours.O[a], file.O[a]) < 1.5e-5);
    ObservationMatrix pattern_ours = ours.O[a], pattern_file = file.O[a];
    for (auto* m : {&pattern_ours, &pattern_file})
      for (int k = 0; k < m->outerSize(); ++k)
        for (ObservationMatrix::InnerIterator it(*m, k); it; ++it) it.valueRef() = 1.0;
    CHECK(sparse_max_difference(pattern_ours, pattern_file) == 0.0);
  }
  CHECK((ours.R - file.R).cwiseAbs().maxCoeff() < 1e-9);
}

}  // namespace

TEST_CASE("hallway equals hallway.POMDP up to the file's 6-decimal rounding", "[domains][cassandra]") {
  check_against_file(domains::hallway(), "hallway.POMDP", 56, 8e-6);  // 0.017865 vs 1/56
}

TEST_CASE("hallway2 equals hallway2.POMDP up to the file's 6-decimal rounding", "[domains][cassandra]") {
  check_against_file(domains::hallway2(), "hallway2.POMDP", 68, 5.6e-5);  // 0.011419 vs 1/88
}

TEST_CASE("hallway: hand-checked moves, turns, sensing and goal", "[domains]") {
  const Pomdp p = domains::hallway();
  const int fwd = action(p, "forward");
  // Corridor cell 2 (above the first alcove, cell 11), facing east.
  const int c2e = state(p, "c2-E");
  CHECK(t(p, fwd, c2e, state(p, "c3-E")) == Approx(0.8));
  CHECK(t(p, fwd, c2e, state(p, "c11-S")) == Approx(0.05));   // slipped right, into the alcove
  CHECK(t(p, fwd, c2e, state(p, "c1-E")) == Approx(0.025));   // backwards, same heading
  CHECK(t(p, fwd, c2e, state(p, "c1-W")) == Approx(0.025));   // backwards, facing the way it moved
  CHECK(t(p, fwd, c2e, c2e) == Approx(0.1));                  // 0.05 no move + 0.05 slip into the north wall
  CHECK(t(p, action(p, "turn-left"), c2e, state(p, "c2-N")) == Approx(0.7));
  CHECK(t(p, action(p, "turn-around"), c2e, state(p, "c2-W")) == Approx(0.6));
  CHECK(t(p, action(p, "turn-around"), c2e, c2e) == Approx(0.1));
  CHECK(t(p, action(p, "stay"), c2e, c2e) == 1.0);
  // Corridor end, facing north: walls ahead, left and behind, opening to the right.
  CHECK(o(p, 0, state(p, "c0-N"), observation(p, "walls-FBL")) == Approx(0.9 * 0.9 * 0.9 * 0.95));
  CHECK(o(p, 0, state(p, "c0-N"), observation(p, "walls-none")) == Approx(0.1 * 0.1 * 0.1 * 0.95));
  // Landmarks above the alcoves when facing south; the goal is the fourth alcove (cell 14).
  CHECK(o(p, 0, state(p, "c2-S"), observation(p, "landmark1")) == 1.0);
  CHECK(o(p, 0, state(p, "c8-S"), observation(p, "landmark4")) == 1.0);
  CHECK(o(p, 3, state(p, "c14-W"), observation(p, "goal")) == 1.0);
  CHECK(p.R(state(p, "c8-S"), fwd) == Approx(0.8));   // entering the goal pays 1
  CHECK(p.R(state(p, "c14-N"), fwd) == 0.0);          // the goal restarts from b0
  CHECK(t(p, fwd, state(p, "c14-N"), state(p, "c0-N")) == Approx(1.0 / 56));
  CHECK(p.start[state(p, "c14-N")] == 0.0);
}
