// Hand-checked entries of rocksample, tag and image-search.
#include <catch2/catch.hpp>

#include <set>

#include "domain_test_support.hpp"
#include "stdlib/domains/image_search.hpp"
#include "stdlib/domains/rocksample.hpp"
#include "stdlib/domains/tag.hpp"

using namespace ppi;
using namespace ppi::domain_tests;

TEST_CASE("rocksample(4,4): moves, exits, sampling and the distance-dependent sensor", "[domains]") {
  const Pomdp p = domains::rocksample(4, 4);
  const int st = state(p, "st");
  CHECK(p.start[state(p, "s020110")] == 1.0 / 16);
  CHECK(t(p, action(p, "amn"), state(p, "s020110"), state(p, "s030110")) == 1.0);
  CHECK(t(p, action(p, "ame"), state(p, "s320110"), st) == 1.0);
  CHECK(p.R(state(p, "s320110"), action(p, "ame")) == 10.0);
  CHECK(p.R(state(p, "s000110"), action(p, "amw")) == -100.0);
  CHECK(t(p, action(p, "amw"), state(p, "s000110"), st) == 1.0);
  // Rock 1 is at (2,1); sampling it when good pays 10 and makes it bad.
  CHECK(t(p, action(p, "as"), state(p, "s210100"), state(p, "s210000")) == 1.0);
  CHECK(p.R(state(p, "s210100"), action(p, "as")) == 10.0);
  CHECK(p.R(state(p, "s210000"), action(p, "as")) == -10.0);
  CHECK(p.R(state(p, "s220000"), action(p, "as")) == -100.0);
  // Check rock 3 at (1,0) from (0,0), distance 1: accuracy (1 + e^−1)/2, printed to 6 decimals.
  CHECK(o(p, action(p, "ac3"), state(p, "s000000"), observation(p, "obad")) == 0.683940);
  CHECK(o(p, action(p, "ac3"), state(p, "s100001"), observation(p, "ogood")) == 1.0);  // on the rock
  CHECK(o(p, action(p, "amn"), state(p, "s100001"), observation(p, "ogood")) == 1.0);
  CHECK(t(p, action(p, "ac0"), st, st) == 1.0);
}

TEST_CASE("rocksample layouts: Smith's instances and the deterministic general rule", "[domains]") {
  const auto l78 = domains::rocksample_layout(7, 8);
  CHECK(l78.start == std::pair{0, 3});
  CHECK(l78.rocks[3] == std::pair{6, 3});
  const auto a = domains::rocksample_layout(6, 5), b = domains::rocksample_layout(6, 9);
  CHECK(a.start == std::pair{0, 3});
  CHECK(std::equal(a.rocks.begin(), a.rocks.end(), b.rocks.begin()));  // nested in k
  std::set<std::pair<int, int>> cells(b.rocks.begin(), b.rocks.end());
  CHECK(cells.size() == 9);
  CHECK(cells.count(b.start) == 0);
  for (const auto& [x, y] : b.rocks) CHECK((x >= 0 && x < 6 && y >= 0 && y < 6));
  CHECK(domains::rocksample_layout(6, 5).rocks == a.rocks);  // reproducible
  // The names stay unambiguous beyond n = 10.
  CHECK(domains::rocksample(11, 1).state_names[(10 * 11 + 3) * 2 + 1] == "s10_3_1");
}

TEST_CASE("tag: robot moves, the opponent runs away, catching and observing", "[domains]") {
  const Pomdp p = domains::tag();
  auto s = [](int robot, int opp) { return robot * 30 + opp; };
  const int north = action(p, "North"), east = action(p, "East"), catch_ = action(p, "Catch");
  // Robot 0 (0,0), opponent 5 (5,0): robot to 10; opponent stays 0.4, east 0.4, north 0.2.
  CHECK(t(p, north, s(0, 5), s(10, 5)) == Approx(0.4));
  CHECK(t(p, north, s(0, 5), s(10, 6)) == Approx(0.4));
  CHECK(t(p, north, s(0, 5), s(10, 15)) == Approx(0.2));
  // Into the room: cell 15 (5,1) north is cell 20 (5,2); cell 14 (4,1) north is a wall.
  // Opponent at 16 (6,1): east 0.4 (to 17); same row as robot 15, so north 0.2 (to 21), south 0.2.
  CHECK(t(p, north, s(15, 16), s(20, 17)) == Approx(0.4));
  CHECK(t(p, north, s(15, 16), s(20, 21)) == Approx(0.2));
  CHECK(t(p, north, s(15, 16), s(20, 6)) == Approx(0.2));
  CHECK(t(p, north, s(14, 16), s(14, 17)) == Approx(0.4));
  // Cornered: robot 0, opponent 19 (9,1) cannot step away along either axis.
  CHECK(t(p, north, s(0, 19), s(10, 19)) == Approx(1.0));
  CHECK(t(p, catch_, s(7, 7), s(7, 29)) == 1.0);
  CHECK(t(p, catch_, s(7, 8), s(7, 8)) == 1.0);
  CHECK(p.R(s(7, 7), catch_) == 10.0);
  CHECK(p.R(s(7, 8), catch_) == -10.0);
  CHECK(p.R(s(7, 29), catch_) == 0.0);
  CHECK(p.R(s(7, 8), east) == -1.0);
  CHECK(o(p, east, s(7, 7), observation(p, "yes")) == 1.0);
  CHECK(o(p, east, s(7, 8), observation(p, "o7")) == 1.0);
  CHECK(o(p, catch_, s(7, 29), observation(p, "o7")) == 1.0);
  CHECK(p.start[s(3, 4)] == Approx(1.0 / 841));
  CHECK(p.start[s(3, 29)] == 0.0);
}

TEST_CASE("image-search: filters, zooming, submitting and the expert's 416", "[domains]") {
  const Pomdp p = domains::image_search();
  const int run = action(p, "run-filter"), submit = action(p, "submit");
  const int done = state(p, "submitted");
  CHECK(done == 16320);
  CHECK(state(p, "t11-k1w11-f1") == 0);
  CHECK(state(p, "t23-k2w12-f2") == 1 + 8 * 2 + 64 * 1 + 192 * 2);
  // The expert on target (6, 3): quadrants 2 (high x, low y), then 3, then 2, then the pixel.
  double total = 0.0;
  int s = state(p, "t63-k1w11-f1");
  CHECK(p.start[s] == 1.0 / 64);
  auto act = [&](const std::string& name) {
    const int a = action(p, name);
    total += p.R(s, a);
    int next = -1;
    for (TransitionMatrix::InnerIterator it(p.T[a], s); it; ++it) next = static_cast<int>(it.col());
    s = next;
    return a;
  };
  const std::vector<std::pair<std::string, std::string>> expert = {
      {"run-filter", "q2"}, {"zoom2", ""}, {"filter2", ""}, {"run-filter", "q3"}, {"zoom3", ""},
      {"filter3", ""},      {"run-filter", "q2"}, {"zoom2", ""}};
  for (const auto& [name, seen] : expert) {
    const int a = act(name);
    if (!seen.empty()) CHECK(o(p, a, s, observation(p, seen)) == 1.0);
  }
  CHECK(p.state_names[s] == "t63-k4w63-f3");
  CHECK(o(p, run, s, observation(p, "q1")) == Approx(0.2));  // no filter works at level 4
  act("submit");
  CHECK(s == done);
  CHECK(total == 416.0);
  CHECK(p.R(state(p, "t63-k4w53-f3"), submit) == -250.0);
  CHECK(p.R(state(p, "t63-k3w32-f3"), run) == -4.0);
  CHECK(o(p, run, state(p, "t63-k3w32-f1"), observation(p, "outside")) == Approx(0.2));
  CHECK(t(p, action(p, "zoom-out"), state(p, "t63-k3w32-f1"), state(p, "t63-k2w21-f1")) == 1.0);
  CHECK(t(p, action(p, "zoom-out"), state(p, "t63-k1w11-f1"), state(p, "t63-k1w11-f1")) == 1.0);
  CHECK(t(p, action(p, "zoom4"), state(p, "t63-k4w63-f2"), state(p, "t63-k4w63-f2")) == 1.0);
  CHECK(t(p, run, done, done) == 1.0);
}
