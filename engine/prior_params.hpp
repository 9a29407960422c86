#pragma once
// What a prior's entry needs beyond the registry's general machinery, for the built-in priors and
// a user's alike: parameters that take a hyperprior (an HDP concentration, a Dirichlet row's
// mass) with their decoders, and the registration of a prior together with its posterior kernel.
#include <string>

#include "engine/registry.hpp"
#include "inference/beam_sampler.hpp"

namespace ppi {

/// The hyperprior values `~ gamma(shape, rate)` and `~ dirichlet(h)`, as a parameter's default.
Value gamma_prior(double shape, double rate);
Value dirichlet_prior(double h);

/// `alpha`/`gamma` of an HDP prior: a number > 0 (fixed), or ~ gamma(shape, rate), or ~ fixed(value).
Param concentration_param(std::string name, std::string doc, const Concentration& default_value);
/// A symmetric Dirichlet concentration H of emission or transition rows: a number > 0, or
/// ~ dirichlet(H), or ~ fixed(H).
Param dirichlet_param(std::string name, std::string doc, double default_value);

/// A concentration parameter's checked value as the samplers take it: fixed, or sampled under its
/// gamma hyperprior.
Concentration to_concentration(const Value& v);
/// A Dirichlet parameter's checked value: its number, or the concentration of its hyperprior.
double to_dirichlet(const Value& v);

/// Registers the prior `prior` (EntryKind::world_prior or policy_prior) and its posterior kernel
/// `kernel` in one call: the kernel's entry, and the prior's `role` pointing at it (the approaches
/// ask a prior for `posterior`; the EM baseline for `em`). std::invalid_argument as register_*
/// gives (a name taken, a kernel without a factory), or for another kind.
void register_prior_with_kernel(Registry& registry, EntryKind kind, Entry prior, Entry kernel, const std::string& role = "posterior");

}  // namespace ppi
