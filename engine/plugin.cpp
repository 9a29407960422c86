#include "engine/plugin.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <cstring>

#include "runtime/diagnostic.hpp"

namespace ppi {

namespace {

/// dlsym returns an object pointer; converting it to a function pointer through memcpy avoids the
/// conditionally-supported cast.
template <class Fn>
Fn symbol(void* handle, const char* name) {
  void* p = dlsym(handle, name);
  Fn f = nullptr;
  static_assert(sizeof f == sizeof p);
  std::memcpy(&f, &p, sizeof f);
  return f;
}

}  // namespace

void load_plugin(Registry& registry, const std::filesystem::path& path) {
  const std::string shown = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw UsageError(fmt::format("cannot load plugin '{}': no such file", shown));
  // A bare file name would make dlopen search the library path; a plugin is named by its path.
  const std::string open_path = path.has_parent_path() ? shown : fmt::format("./{}", shown);
  dlerror();
  void* handle = dlopen(open_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw UsageError(fmt::format("cannot load plugin '{}': {}", shown, why ? why : "unknown error"));
  }
  using VersionFn = int (*)();
  using RegisterFn = void (*)(Registry&);
  if (const auto version = symbol<VersionFn>(handle, kPluginVersionSymbol)) {
    const int v = version();
    if (v != PPI_PLUGIN_API_VERSION)
      throw UsageError(fmt::format("cannot load plugin '{}': it was built for plugin API version {}, this ppi has {}; "
                                   "rebuild it against these headers",
                                   shown, v, PPI_PLUGIN_API_VERSION));
  }
  const auto register_fn = symbol<RegisterFn>(handle, kPluginEntryPoint);
  if (!register_fn)
    throw UsageError(fmt::format("cannot load plugin '{}': it defines no entry point {} "
                                 "(extern \"C\" void {}(ppi::Registry&); see engine/plugin.hpp)",
                                 shown, kPluginEntryPoint, kPluginEntryPoint));
  const std::string previous = registry.origin();
  registry.set_origin(shown);
  try {
    register_fn(registry);
  } catch (const std::exception& e) {
    registry.set_origin(previous);
    throw UsageError(fmt::format("plugin '{}' failed to register: {}", shown, e.what()));
  }
  registry.set_origin(previous);
}

}  // namespace ppi
