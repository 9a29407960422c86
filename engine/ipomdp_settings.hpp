#pragma once
// The `ipomdp(...)` world-model prior's parameters, bound to the posterior's settings
// (IpomdpOptions): the registry entry's signature and decoder, and `ppi posterior model`'s flags,
// from one declaration (engine/registry_builtins.cpp).
#include "engine/option_schema.hpp"
#include "inference/ipomdp_posterior.hpp"

namespace ppi {

const OptionSchema<IpomdpOptions>& ipomdp_schema();

}  // namespace ppi
