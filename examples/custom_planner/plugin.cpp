// The plugin's entry point: `ppi solve --plugin libblind_planner.so --planner blind PROBLEM` or
// `ppi infer --plugin libblind_planner.so blind.ppl` loads this shared library and calls it with
// the registry the command uses.
#include "blind_planner.hpp"
#include "engine/plugin.hpp"

PPI_PLUGIN(registry) { blind::register_blind_planner(registry); }
