#pragma once
// User-facing errors. Bad input (a spec, a .POMDP file, a flag) is reported clang-style:
//   file:line:col: error: message
//     the source line
//         ^
// Every front end (Cassandra reader, spec language) throws InputError; the CLI prints what()
// and exits with code 2. Internal failures use other exception types and exit 1.
#include <stdexcept>
#include <string>
#include <string_view>

namespace ppi {

/// Exit codes shared by every subcommand.
enum ExitCode : int { kExitOk = 0, kExitRuntime = 1, kExitBadInput = 2 };

/// A position in a named source text; line and column are 1-based, column counts bytes.
struct SourcePos {
  std::string file;
  int line = 0;
  int col = 0;
};

/// Renders one diagnostic: header line, the source line and a caret under the column.
/// `severity` is "error", "warning" or "note"; an empty source_line omits the two last lines.
std::string render_diagnostic(const SourcePos& pos, std::string_view severity, std::string_view message,
                              std::string_view source_line);

/// Returns line `line` (1-based) of `text` without its newline, or "" when out of range.
std::string_view source_line_of(std::string_view text, int line);

/// Bad user input with a position; what() is the fully rendered diagnostic.
class InputError : public std::runtime_error {
 public:
  InputError(SourcePos pos, std::string message, std::string_view source_line);
  const SourcePos& pos() const { return pos_; }
  const std::string& message() const { return message_; }

 private:
  SourcePos pos_;
  std::string message_;
};

/// Bad user input with no source position (an impossible parameter, a missing file).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ppi
