#pragma once
// Diagnostics of the spec front end (parser and checker). A Diagnostic is data: a span, a
// message and notes; render() turns it into the clang-style text of runtime/diagnostic.hpp
//   examples/tiger.ppl:12:18: error: expected ';' after the declaration
//     environment tiger = pomdp("tiger.95.POMDP")
//                                                ^
//   examples/main.ppl:3:9: note: 'examples/tiger.ppl' included from here
// so that every stage reports *all* its errors and the CLI prints them in one go.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lang/source.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi::lang {

enum class Severity { error, warning, note };

/// A note attached to a diagnostic; an invalid span renders as a bare "note: message" line.
struct Note {
  Span span;
  std::string message;
};

struct Diagnostic {
  Severity severity = Severity::error;
  Span span;  // where the caret goes: its begin
  std::string message;
  std::vector<Note> notes;
};

/// "error", "warning" or "note".
std::string_view to_string(Severity s);

/// Notes naming the include chain of `file`, innermost first ("'b.ppl' included from here" at
/// each include site). Empty for a file nobody included.
std::vector<Note> include_notes(const SourceManager& sources, FileId file);

/// Renders one diagnostic: its header, source line and caret, then each note the same way; one
/// with no place in a source (a command-line setting) as "ppi: error: message". No trailing newline.
std::string render(const SourceManager& sources, const Diagnostic& d);
/// Renders every diagnostic, each followed by a newline.
std::string render(const SourceManager& sources, std::span<const Diagnostic> ds);

/// Number of diagnostics of severity error.
std::size_t error_count(std::span<const Diagnostic> ds);

/// A spec with errors. what() is the rendering of every diagnostic (the CLI prints it and exits
/// with kExitBadInput); pos() and message() are those of the first error.
class SpecError : public InputError {
 public:
  SpecError(const SourceManager& sources, std::vector<Diagnostic> diagnostics);
  const char* what() const noexcept override { return rendered_.c_str(); }
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
  std::string rendered_;
};

/// The candidate closest to `word` by edit distance (case-insensitive, transpositions count as
/// one edit), if it is close enough to be a plausible typo: at most 1 edit for words of up to 4
/// letters, 2 up to 8, 3 beyond. Ties go to the earlier candidate. For "did you mean" messages.
std::optional<std::string_view> closest_match(std::string_view word, std::span<const std::string_view> candidates);

}  // namespace ppi::lang
