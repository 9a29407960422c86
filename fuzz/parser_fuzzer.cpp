// libFuzzer target for the .ppl front end: any byte string must parse without crashing, hanging
// or leaking, every diagnostic must point inside its file and read in plain words, and a spec
// that parses must print back (format_spec) to text that parses to the same tree.
//   fuzz/run.sh [SECONDS]   builds this with clang in build-fuzz/ and runs it on a seed corpus
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lang/ast_printer.hpp"
#include "lang/diagnostics.hpp"
#include "lang/parser.hpp"

namespace {

using namespace ppi::lang;

std::string shape(const ast::Spec& spec, const SourceManager& sm) {
  std::string t = print_tree(spec, sm, TreeOptions{false});
  return t.substr(t.find('\n') + 1);
}

void check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > (1u << 16)) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);

  SourceManager sm;
  sm.set_disk_access(false);
  // In-memory neighbours, so that includes (and include cycles) are exercised too.
  sm.add_file("inc.ppl", "plan pbvi;\ninclude \"fuzz.ppl\";\n");
  sm.add_file("sub/inc.ppl", "experiment { trials = 1; }\ninclude \"../inc.ppl\";\n");
  const FileId file = sm.add_file("fuzz.ppl", text);

  const ParseResult r = parse(sm, file);
  // Messages are in plain words: no parser type names (unless the input itself spells one).
  const bool input_says_boost = text.find("boost") != std::string::npos;
  for (const Diagnostic& d : r.diagnostics) {
    check(d.span.valid() && d.span.file < sm.size() && d.span.end <= sm.text(d.span.file).size());
    check(!d.message.empty() && (input_says_boost || d.message.find("boost") == std::string::npos));
  }
  const std::string rendered = render(sm, r.diagnostics);
  check(r.ok() == r.diagnostics.empty());
  (void)print_tree(r.spec, sm);

  // Round trip of whatever parsed cleanly (includes not followed: the printed text has no home).
  SourceManager sm1;
  sm1.set_disk_access(false);
  const ParseResult direct = parse(sm1, sm1.add_file("fuzz.ppl", text), ParseOptions{50, false});
  if (direct.ok()) {
    const std::string printed = format_spec(direct.spec);
    SourceManager sm2;
    sm2.set_disk_access(false);
    const ParseResult again = parse(sm2, sm2.add_file("printed.ppl", printed), ParseOptions{50, false});
    check(again.ok());
    check(shape(again.spec, sm2) == shape(direct.spec, sm1));
    check(format_spec(again.spec) == printed);
  }

  std::vector<Diagnostic> ds;
  (void)parse_expression(sm, file, ds);
  return 0;
}
