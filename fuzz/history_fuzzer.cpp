// libFuzzer target for the history reader (JSON Lines, runtime/history.hpp): any byte string is
// read or refused with a positioned InputError, and what reads writes back to text that reads to
// the same histories.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "runtime/diagnostic.hpp"
#include "runtime/history.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > (1u << 16)) return 0;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  ppi::Dataset d;
  try {
    d = ppi::Dataset::read_jsonl(in, "fuzz.jsonl");
  } catch (const ppi::InputError& e) {
    if (e.pos().line < 1 || e.pos().col < 1) __builtin_trap();
    return 0;
  } catch (const ppi::UsageError&) {
    return 0;
  }
  std::ostringstream out;
  d.write_jsonl(out);
  std::istringstream again(out.str());
  std::ostringstream out2;
  ppi::Dataset::read_jsonl(again, "written.jsonl").write_jsonl(out2);
  if (out2.str() != out.str()) __builtin_trap();
  return 0;
}
