// What a prior's entry uses (engine/prior_params.hpp): parameters that take hyperpriors and their
// decoders, and the registration of a prior together with its posterior kernel.
#include "engine/prior_params.hpp"

#include <catch2/catch.hpp>

#include <stdexcept>

#include "inference/prior_chain.hpp"

using namespace ppi;

namespace {

Entry toy(const std::string& name) {
  Entry e;
  e.name = name;
  e.doc = "a toy entry";
  return e;
}

Entry toy_kernel(const std::string& name) {
  Entry k = toy(name);
  k.kernel().make_prior = [](const ResolvedCall&) -> std::unique_ptr<PriorKernel> { return nullptr; };
  return k;
}

}  // namespace

TEST_CASE("prior params: hyperprior values decode to what the samplers take", "[prior_params]") {
  CHECK(to_dirichlet(Value::of_real(0.5)) == 0.5);
  CHECK(to_dirichlet(dirichlet_prior(0.25)) == 0.25);
  const Concentration fixed = to_concentration(Value::of_real(3));
  CHECK_FALSE(fixed.sampled);
  CHECK(fixed.value == 3);
  const Concentration sampled = to_concentration(gamma_prior(2, 4));
  CHECK(sampled.sampled);
  CHECK(sampled.shape == 2);
  CHECK(sampled.rate == 4);
  // The declarations take either form, and default to what they are given.
  const Param a = concentration_param("alpha", "α0", Concentration::gamma_prior(1, 1));
  CHECK(a.priors == std::vector<std::string>{"gamma", "fixed"});
  CHECK(to_concentration(*a.default_value).sampled);
  const Param h = dirichlet_param("observations", "H_o", 0.1);
  CHECK(h.priors == std::vector<std::string>{"dirichlet", "fixed"});
  CHECK(to_dirichlet(*h.default_value) == 0.1);
  CHECK_FALSE(h.in_range(0));
}

TEST_CASE("prior params: a prior and its kernel register in one call, the role pointing at the kernel", "[prior_params]") {
  Registry r;
  register_prior_with_kernel(r, EntryKind::world_prior, toy("toy_world"), toy_kernel("toy_world_gibbs"));
  const Entry* prior = r.find(EntryKind::world_prior, "toy_world");
  const Entry* kernel = r.find(EntryKind::kernel, "toy_world_gibbs");
  REQUIRE(prior);
  REQUIRE(kernel);
  CHECK(prior->factor().kernels.at("posterior") == "toy_world_gibbs");
  CHECK(kernel->kernel().updates == "M");
  register_prior_with_kernel(r, EntryKind::policy_prior, toy("toy_policy"), toy_kernel("toy_policy_gibbs"), "posterior");
  CHECK(r.find(EntryKind::kernel, "toy_policy_gibbs")->kernel().updates == "π_e");
  // Another role (the EM baseline asks a world prior for `em`).
  register_prior_with_kernel(r, EntryKind::world_prior, toy("toy_fit"), toy_kernel("toy_fit_em"), "em");
  CHECK(r.find(EntryKind::world_prior, "toy_fit")->factor().kernels.at("em") == "toy_fit_em");
  // A name taken is the registry's error; an environment is not a prior.
  CHECK_THROWS_AS(register_prior_with_kernel(r, EntryKind::world_prior, toy("toy_world"), toy_kernel("other")), std::invalid_argument);
  CHECK_THROWS_AS(register_prior_with_kernel(r, EntryKind::environment, toy("x"), toy_kernel("y")), std::invalid_argument);
}
