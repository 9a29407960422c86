#pragma once
// The .ppl parser: text -> ast::Spec with a Span on every node, plus every syntax error of the
// file (and of the files it includes) in one run. Errors do not stop the parse: after one, the
// parser resynchronises at the next `;` or `}` (or at a statement keyword that starts a line)
// and carries on, so a spec with three typos reports three errors.
//
// The grammar (docs/language.md has the full description):
//   spec        = { statement } ;
//   statement   = "environment" NAME "=" expr ";"      | "expert" NAME "=" expr ";"
//               | "world" NAME "~" call ";"             | "policy" NAME "~" call ";"
//               | "couple" NAME "(" NAME "|" NAME ")" "=" expr ";"
//               | "schedule" NAME "=" expr ";"
//               | "infer" NAME ( block [";"] | ";" )   | "plan" call { "," call } ";"
//               | "experiment" block [";"]             | "include" STRING ";"
//               | "sweep" "{" { NAME [ "." NAME ] "=" expr { "," expr } ";" } "}" [";"] ;
//   block       = "{" { NAME ( "=" expr | "~" call ) ";" } "}" ;
//   call        = NAME [ "(" [ arg { "," arg } ] ")" ] ;
//   arg         = NAME "=" expr | NAME "~" call | expr ;
//   expr        = term { ("+" | "-") term } ;          term  = unary { ("*" | "/") unary } ;
//   unary       = "-" unary | power ;                  power = primary [ "^" unary ] ;
//   primary     = NUMBER | STRING | call | "(" expr ")" ;
// Comments: `// ...`, `# ...` (to the end of the line) and `/* ... */`.
//
// Spirit X3 is an implementation detail of lang/parser.cpp; nothing here depends on it.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "lang/ast.hpp"
#include "lang/diagnostics.hpp"
#include "lang/source.hpp"

namespace ppi::lang {

/// Limits that keep hostile input from exhausting the stack.
inline constexpr int kMaxNesting = 100;         // nested calls, parentheses and unary minus
inline constexpr int kMaxOperators = 1000;      // binary operators in one statement
inline constexpr int kMaxIncludeDepth = 32;     // include chain length

struct ParseOptions {
  /// Stop after this many errors (a note on the last one says so).
  std::size_t max_errors = 50;
  /// Parse the files named by `include` (false: IncludeDecl nodes stay empty).
  bool follow_includes = true;
};

struct ParseResult {
  ast::Spec spec;
  std::vector<Diagnostic> diagnostics;
  bool ok() const { return error_count(diagnostics) == 0; }
};

/// Parses file `root` of `sources` and, recursively, every file it includes (added to `sources`).
/// Never throws for bad input: every problem is a diagnostic, and the statements that did parse
/// are in the result.
ParseResult parse(SourceManager& sources, FileId root, const ParseOptions& options = {});

/// Loads `path` into `sources` and parses it. Throws ppi::UsageError when the file cannot be read.
ParseResult parse_file(SourceManager& sources, const std::filesystem::path& path, const ParseOptions& options = {});

/// parse(), then throws SpecError (an InputError whose what() lists every diagnostic) if there
/// was any error.
ast::Spec parse_or_throw(SourceManager& sources, FileId root, const ParseOptions& options = {});

/// Parses the whole of file `file` as one expression (for command-line overrides such as
/// `--set samples=100`). Returns nullopt after adding diagnostics when it is not one.
std::optional<ast::Expr> parse_expression(SourceManager& sources, FileId file, std::vector<Diagnostic>& diagnostics);

}  // namespace ppi::lang
