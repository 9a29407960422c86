// The plugin's entry point: `ppi infer --plugin libdrift_world.so drift.ppl` loads this shared
// library and calls it with the registry the command uses.
#include "drift.hpp"
#include "engine/plugin.hpp"

PPI_PLUGIN(registry) { drift::register_drift(registry); }
