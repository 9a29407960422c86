// libFuzzer target for the finite-state-controller JSON reader (runtime/fsc.hpp): any byte string
// is read or refused (InputError with a position for bad JSON, UsageError for a bad controller),
// and a controller that reads writes back to text that reads to the same controller.
#include <cstddef>
#include <cstdint>
#include <string>

#include "runtime/diagnostic.hpp"
#include "runtime/fsc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > (1u << 16)) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string written;
  try {
    written = ppi::Fsc::read_json(text, "fuzz.json").to_json_text();
  } catch (const ppi::InputError& e) {
    if (e.pos().line < 1 || e.pos().col < 1) __builtin_trap();
    return 0;
  } catch (const ppi::UsageError&) {
    return 0;
  }
  if (ppi::Fsc::read_json(written, "written.json").to_json_text() != written) __builtin_trap();
  return 0;
}
