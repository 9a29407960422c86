#pragma once
// Plugins: shared libraries that add entries to a Registry at run time (`ppi check --plugin
// libmine.so ...`). A plugin defines one C entry point,
//
//   extern "C" void ppi_register_plugin(ppi::Registry& registry);
//
// in which it calls the same registry.register_... functions the built-ins use. Write it with
// the PPI_PLUGIN macro below, which also exports the API version the plugin was compiled
// against (checked at load time):
//
//   #include "engine/plugin.hpp"
//   PPI_PLUGIN(registry) { registry.register_world_prior(my_prior_entry()); }
//
// Build the plugin against the ppi headers only (the CMake target ppi::headers) and do not link
// libppi: its calls into ppi resolve to the `ppi` executable that loads it, which exports the
// whole library. A plugin is loaded with dlopen(RTLD_NOW | RTLD_LOCAL) and never unloaded (the
// registry keeps pointers into it). Entries it adds record the plugin's path as their origin.
#include <filesystem>

#include "engine/registry.hpp"

/// Bumped whenever a type a plugin sees changes layout, or a function it may call changes:
/// Registry, Entry and its parts (EnvironmentPart, ExpertPart, FactorPart with KernelPick,
/// SchedulePart, PlannerPart, ActionRulePart, ApproachPart, KernelPart), Param, Value,
/// ResolvedCall, Argument; PriorKernel, PriorChain, IohmmData (IohmmSpec, OutputChannel,
/// IohmmEpisode), HdpParameters, FiniteDraw, IterationStats, PseudoCounts, BeamState; Kernel,
/// KernelContext, InferenceState, InferenceInputs; Planner, SolvedModel, PlannedPolicy; Expert;
/// WorldSimulator, WorldEpisode, WorldSymbols, WorldStep;
/// ActionRule, SampleAgent; the approach templates (ApproachRules); the helpers of
/// engine/prior_params.hpp and engine/option_schema.hpp.
#define PPI_PLUGIN_API_VERSION 7

#define PPI_PLUGIN(registry)                                                           \
  extern "C" __attribute__((visibility("default"))) int ppi_plugin_api_version() {   \
    return PPI_PLUGIN_API_VERSION;                                                     \
  }                                                                                    \
  extern "C" __attribute__((visibility("default"))) void ppi_register_plugin(ppi::Registry& registry)

namespace ppi {

/// The entry point's name and the version symbol's name.
inline constexpr const char* kPluginEntryPoint = "ppi_register_plugin";
inline constexpr const char* kPluginVersionSymbol = "ppi_plugin_api_version";

/// Loads the plugin at `path` and lets it register its entries into `registry`. Throws
/// ppi::UsageError with a sentence when the file cannot be loaded (missing, not a shared library,
/// unresolved symbols), has no entry point, was built for another API version, or its
/// registration fails (e.g. a name already taken); entries it added before failing stay.
void load_plugin(Registry& registry, const std::filesystem::path& path);

}  // namespace ppi
