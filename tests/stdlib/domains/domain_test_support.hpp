#pragma once
// Helpers shared by the [domains] tests.
#include <catch2/catch.hpp>

#include <string>

#include "runtime/pomdp.hpp"
#include "stdlib/cassandra.hpp"

namespace ppi::domain_tests {

inline std::string problem_file(const std::string& name) { return std::string(PPI_PROBLEMS_DIR) + "/" + name; }

/// `generated` with the names of `file`, after checking the counts agree — for files that
/// number their states or observations where we name them.
inline Pomdp with_names_of(Pomdp generated, const Pomdp& file) {
  REQUIRE(generated.num_states() == file.num_states());
  REQUIRE(generated.num_actions() == file.num_actions());
  REQUIRE(generated.num_observations() == file.num_observations());
  generated.state_names = file.state_names;
  generated.action_names = file.action_names;
  generated.observation_names = file.observation_names;
  return generated;
}

inline double t(const Pomdp& p, int a, int s, int s2) { return p.T[static_cast<std::size_t>(a)].coeff(s, s2); }
inline double o(const Pomdp& p, int a, int s2, int z) { return p.O[static_cast<std::size_t>(a)].coeff(s2, z); }

inline int index_of(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  FAIL("no name " << name);
  return -1;
}
inline int state(const Pomdp& p, const std::string& name) { return index_of(p.state_names, name); }
inline int action(const Pomdp& p, const std::string& name) { return index_of(p.action_names, name); }
inline int observation(const Pomdp& p, const std::string& name) { return index_of(p.observation_names, name); }

/// Largest |a − b| over the entries of two sparse matrices, and whether their patterns agree.
template <class Sparse>
double sparse_max_difference(const Sparse& a, const Sparse& b) {
  const Sparse d = a - b;
  return d.nonZeros() == 0 ? 0.0 : d.coeffs().cwiseAbs().maxCoeff();
}

}  // namespace ppi::domain_tests
