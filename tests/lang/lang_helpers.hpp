#pragma once
// Shared by the lang tests: golden-file plumbing, a compact s-expression of expressions, and a
// walker that checks the span invariants of a whole tree.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lang/ast.hpp"
#include "lang/ast_printer.hpp"
#include "lang/parser.hpp"
#include "lang/source.hpp"

namespace lang_test {

namespace fs = std::filesystem;
using namespace ppi::lang;

inline const fs::path& source_dir() {
  static const fs::path p = PPI_SOURCE_DIR;
  return p;
}
inline fs::path golden_dir() { return source_dir() / "tests" / "lang" / "golden"; }

inline bool updating_golden() {
  const char* e = std::getenv("PPI_UPDATE_GOLDEN");
  return e && std::string(e) == "1";
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

/// Checks `actual` against the golden file `expected`, or rewrites it under PPI_UPDATE_GOLDEN=1.
inline void compare_with_golden(const fs::path& expected, const std::string& actual) {
  if (updating_golden()) {
    write_file(expected, actual);
    return;
  }
  INFO("expected file " << expected.string() << " (PPI_UPDATE_GOLDEN=1 regenerates it)");
  REQUIRE(fs::exists(expected));
  CHECK(read_file(expected) == actual);
}

/// The *.ppl files directly in `dir`, sorted by name.
inline std::vector<fs::path> ppl_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".ppl") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// Compact structure of an expression: (+ 1 (* 2 3)), (neg x), f(a=1,~g(2)), "s".
inline std::string sexpr(const ast::Expr& e) {
  using namespace ast;
  return std::visit(overloaded{[](const Number& n) { return n.text; },
                               [](const String& s) { return quote_string(s.value); },
                               [](const Call& c) {
                                 std::string out = c.callee.name;
                                 if (!c.has_parens) return out;
                                 out += '(';
                                 for (std::size_t i = 0; i < c.args.size(); ++i) {
                                   if (i) out += ',';
                                   const Arg& a = c.args[i];
                                   if (a.kind == ArgKind::value) out += a.name.name + "=";
                                   if (a.kind == ArgKind::prior) out += a.name.name + "~";
                                   out += sexpr(a.value);
                                 }
                                 return out + ')';
                               },
                               [](const Negate& n) { return "(neg " + sexpr(*n.operand) + ")"; },
                               [](const Binary& b) {
                                 return std::string("(") + static_cast<char>(b.op) + " " + sexpr(*b.lhs) + " " +
                                        sexpr(*b.rhs) + ")";
                               }},
                    e.node);
}

/// Checks every span of a tree: valid, ordered, inside its file and inside its parent; the text
/// of a name or number span is the name or number. Collects failures as readable strings.
class SpanChecker {
 public:
  explicit SpanChecker(const SourceManager& sm) : sm_(sm) {}
  const std::vector<std::string>& failures() const { return failures_; }

  void spec(const ast::Spec& s) {
    for (const ast::Statement& st : s.statements) statement(st);
  }

 private:
  void check(const Span& child, const Span& parent, const char* what) {
    if (!child.valid() || child.file >= sm_.size()) {
      failures_.push_back(std::string(what) + ": invalid span");
      return;
    }
    if (child.begin > child.end || child.end > sm_.text(child.file).size() || child.begin == child.end)
      failures_.push_back(std::string(what) + ": bad range");
    if (parent.valid() && (child.file != parent.file || child.begin < parent.begin || child.end > parent.end))
      failures_.push_back(std::string(what) + ": outside its parent at " + std::to_string(child.begin));
  }

  void ident(const ast::Ident& id, const Span& parent) {
    check(id.span, parent, "ident");
    if (sm_.slice(id.span) != id.name) failures_.push_back("ident text " + id.name);
  }

  void expr(const ast::Expr& e, const Span& parent) {
    using namespace ast;
    const Span s = e.span();
    check(s, parent, "expr");
    std::visit(overloaded{[&](const Number& n) {
                            if (sm_.slice(n.span) != n.text) failures_.push_back("number text " + n.text);
                          },
                          [&](const String&) {},
                          [&](const Call& c) { call(c, parent); },
                          [&](const Negate& n) { expr(*n.operand, s); },
                          [&](const Binary& b) {
                            expr(*b.lhs, s);
                            expr(*b.rhs, s);
                          }},
               e.node);
  }

  void call(const ast::Call& c, const Span& parent) {
    check(c.span, parent, "call");
    ident(c.callee, c.span);
    for (const ast::Arg& a : c.args) arg(a, c.span);
  }

  void arg(const ast::Arg& a, const Span& parent) {
    check(a.span, parent, "arg");
    if (a.kind != ast::ArgKind::positional) ident(a.name, a.span);
    if (a.kind == ast::ArgKind::prior && !a.value.as<ast::Call>()) failures_.push_back("prior without a call");
    expr(a.value, a.span);
  }

  void block(const ast::Block& b, const Span& parent) {
    check(b.span, parent, "block");
    for (const ast::Arg& a : b.settings) {
      if (a.kind == ast::ArgKind::positional) failures_.push_back("positional setting");
      arg(a, b.span);
    }
  }

  void statement(const ast::Statement& st) {
    using namespace ast;
    const Span s = st.span();
    check(s, Span{}, "statement");
    std::visit(overloaded{[&](const EnvironmentDecl& d) { ident(d.name, s), expr(d.value, s); },
                          [&](const ExpertDecl& d) { ident(d.name, s), expr(d.value, s); },
                          [&](const WorldDecl& d) { ident(d.name, s), call(d.prior, s); },
                          [&](const PolicyDecl& d) { ident(d.name, s), call(d.prior, s); },
                          [&](const CoupleDecl& d) {
                            ident(d.name, s), ident(d.policy, s), ident(d.world, s), expr(d.value, s);
                          },
                          [&](const ScheduleDecl& d) { ident(d.name, s), expr(d.value, s); },
                          [&](const InferDecl& d) {
                            ident(d.approach, s);
                            if (d.block) block(*d.block, s);
                          },
                          [&](const PlanDecl& d) {
                            for (const Call& c : d.planners) call(c, s);
                          },
                          [&](const ExperimentDecl& d) { block(d.block, s); },
                          [&](const SweepDecl& d) {
                            for (const SweepAxis& a : d.axes) {
                              check(a.span, s, "sweep axis");
                              ident(a.key, a.span);
                              for (const Expr& v : a.values) expr(v, a.span);
                            }
                          },
                          [&](const IncludeDecl& d) {
                            check(d.path.span, s, "include path");
                            for (const Statement& inner : d.statements) statement(inner);
                          }},
               st.node);
  }

  const SourceManager& sm_;
  std::vector<std::string> failures_;
};

/// The tree without spans and without its first line (the file name), to compare two texts.
inline std::string shape(const ast::Spec& spec, const SourceManager& sm) {
  std::string t = print_tree(spec, sm, TreeOptions{false});
  return t.substr(t.find('\n') + 1);
}

}  // namespace lang_test
