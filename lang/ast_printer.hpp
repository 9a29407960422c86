#pragma once
// Two printings of the AST:
//  * print_tree: a canonical indented tree, one node per line with its span, for golden tests
//    and `--dump=ast`:
//        spec "examples/tiger.ppl"
//          environment @1:1-1:46
//            name tiger @1:13-1:18
//            call pomdp(...) @1:21-1:45
//              arg positional @1:27-1:44
//                string "tiger.95.POMDP" @1:27-1:44
//    Spans print as @LINE:COL-LINE:COL (the end is the column just past the node); the statements
//    of an included file follow its include, under a `file "NAME"` line.
//  * format_spec: the spec back as .ppl source in a canonical layout (one statement per line,
//    one setting per line, minimal parentheses). Parsing the output gives the same tree; comments
//    are not kept. Included files are not expanded: an include prints as `include "path";`.
#include <string>

#include "lang/ast.hpp"
#include "lang/source.hpp"

namespace ppi::lang {

struct TreeOptions {
  bool spans = true;  // false: leave out the @spans (to compare trees of different texts)
};

std::string print_tree(const ast::Spec& spec, const SourceManager& sources, const TreeOptions& options = {});

/// .ppl source of a whole spec (ends with a newline), of one statement (no newline) and of
/// one expression.
std::string format_spec(const ast::Spec& spec);
std::string format_statement(const ast::Statement& statement);
std::string format_expr(const ast::Expr& expr);
std::string format_call(const ast::Call& call);

/// A string literal with escapes, as the parser reads it back.
std::string quote_string(std::string_view value);

}  // namespace ppi::lang
