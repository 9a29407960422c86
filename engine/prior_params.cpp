#include "engine/prior_params.hpp"

#include <stdexcept>
#include <utility>

namespace ppi {
namespace {

Value hyperprior(std::string name, std::vector<Argument> args) {
  ResolvedCall c;
  c.kind = EntryKind::hyperprior;
  c.entry = std::move(name);
  c.args = std::move(args);
  return Value::of_call(std::move(c), true);
}

}  // namespace

Value gamma_prior(double shape, double rate) {
  return hyperprior("gamma", {{"shape", Value::of_real(shape), false}, {"rate", Value::of_real(rate), false}});
}

Value dirichlet_prior(double h) { return hyperprior("dirichlet", {{"concentration", Value::of_real(h), false}}); }

Param concentration_param(std::string name, std::string doc, const Concentration& default_value) {
  const Value d = default_value.sampled ? gamma_prior(default_value.shape, default_value.rate) : Value::of_real(default_value.value);
  return Param::real(std::move(name), std::move(doc)).above(0).or_prior({"gamma", "fixed"}).defaults_to(d);
}

Param dirichlet_param(std::string name, std::string doc, double default_value) {
  return Param::real(std::move(name), std::move(doc)).above(0).or_prior({"dirichlet", "fixed"}).defaults_to(dirichlet_prior(default_value));
}

Concentration to_concentration(const Value& v) {
  if (v.is_number()) return Concentration::fixed(v.number());
  const ResolvedCall& c = *v.call;
  if (c.entry == "gamma") return Concentration::gamma_prior(c.number("shape"), c.number("rate"));
  return Concentration::fixed(c.number("value"));
}

double to_dirichlet(const Value& v) {
  if (v.is_number()) return v.number();
  const ResolvedCall& c = *v.call;
  return c.entry == "dirichlet" ? c.number("concentration") : c.number("value");
}

void register_prior_with_kernel(Registry& registry, EntryKind kind, Entry prior, Entry kernel, const std::string& role) {
  if (kind != EntryKind::world_prior && kind != EntryKind::policy_prior)
    throw std::invalid_argument("register_prior_with_kernel: a world-model or a policy prior");
  prior.factor().kernels[role] = kernel.name;
  if (kernel.kernel().updates.empty()) kernel.kernel().updates = kind == EntryKind::world_prior ? "M" : "π_e";
  if (kind == EntryKind::world_prior) registry.register_world_prior(std::move(prior));
  else registry.register_policy_prior(std::move(prior));
  registry.register_kernel(std::move(kernel));
}

}  // namespace ppi
