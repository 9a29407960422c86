// libFuzzer target for the Cassandra .POMDP reader: any byte string must be read or refused with
// a positioned InputError (or a UsageError) — never a crash, hang, leak or unbounded allocation —
// and a file that reads must write back (to_cassandra) to text that reads to the same text.
//   fuzz/run.sh [SECONDS]   builds every target with clang in build-fuzz/ and runs them
#include <cstddef>
#include <cstdint>
#include <string>

#include "runtime/diagnostic.hpp"
#include "stdlib/cassandra.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > (1u << 16)) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string written;
  try {
    written = ppi::to_cassandra(ppi::read_cassandra(text, "fuzz.POMDP"));
  } catch (const ppi::InputError& e) {
    if (e.pos().line < 1 || e.pos().col < 1) __builtin_trap();  // every error points into the file
    return 0;
  } catch (const ppi::UsageError&) {
    return 0;
  }
  // The canonical text is a fixed point.
  if (ppi::to_cassandra(ppi::read_cassandra(written, "written.POMDP")) != written) __builtin_trap();
  return 0;
}
