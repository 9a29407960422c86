// The plugin's entry point: `ppi check --plugin libsticky_dirichlet.so spec.ppl` loads this
// shared library and calls it with the registry the command uses.
#include "engine/plugin.hpp"
#include "sticky_dirichlet.hpp"

PPI_PLUGIN(registry) { sticky::register_sticky_dirichlet(registry); }
