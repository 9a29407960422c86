#include <catch2/catch.hpp>

#include "runtime/rng.hpp"

using namespace ppi;

TEST_CASE("streams are reproducible and distinct per path", "[rng]") {
  Rng a = make_rng(7, {1, 2}), b = make_rng(7, {1, 2}), c = make_rng(7, {2, 1}), d = make_rng(8, {1, 2});
  const auto x = a();
  CHECK(x == b());
  CHECK(x != c());
  CHECK(x != d());
  CHECK(derive_seed(7, {}) != derive_seed(7, {0}));
}

TEST_CASE("uniform01 stays in the half-open unit interval with the right mean", "[rng]") {
  Rng rng = make_rng(3);
  double sum = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = uniform01(rng);
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
  }
  CHECK(sum / n == Approx(0.5).margin(0.005));  // 5 sd of the mean is 0.0046
}

TEST_CASE("sample_index follows the weights", "[rng]") {
  Rng rng = make_rng(11);
  const std::vector<double> w = {1.0, 0.0, 3.0};
  std::array<int, 3> counts{};
  for (int i = 0; i < 40000; ++i) ++counts[static_cast<std::size_t>(sample_index(rng, w, 4.0))];
  CHECK(counts[1] == 0);
  CHECK(counts[0] / 40000.0 == Approx(0.25).margin(0.011));  // ~5 sd
}
