#include "lang/ast_printer.hpp"
#include "runtime/text.hpp"

#include <fmt/format.h>

namespace ppi::lang {

namespace {

using namespace ast;

const char* kind_name(ArgKind k) {
  switch (k) {
    case ArgKind::positional: return "positional";
    case ArgKind::value: return "=";
    case ArgKind::prior: return "~";
  }
  return "?";
}

class TreePrinter {
 public:
  TreePrinter(const SourceManager& sources, const TreeOptions& options) : sources_(sources), options_(options) {}

  std::string print(const Spec& spec) {
    line(0, fmt::format("spec {}", text::quoted(spec.file < sources_.size() ? sources_.name(spec.file) : "", text::ControlBytes::hex)));
    for (const Statement& s : spec.statements) statement(1, s);
    return std::move(out_);
  }

 private:
  std::string at(const Span& s) const {
    if (!options_.spans) return "";
    if (!s.valid() || s.file >= sources_.size()) return " @?";
    const LineCol b = sources_.line_col(s.file, s.begin);
    const LineCol e = sources_.line_col(s.file, s.end);
    return fmt::format(" @{}:{}-{}:{}", b.line, b.col, e.line, e.col);
  }

  void line(int depth, const std::string& text) {
    out_.append(static_cast<std::size_t>(depth) * 2, ' ');
    out_ += text;
    out_ += '\n';
  }

  void ident(int depth, const char* role, const Ident& id) { line(depth, fmt::format("{} {}{}", role, id.name, at(id.span))); }

  void expr(int depth, const Expr& e) {
    std::visit(overloaded{[&](const Number& n) {
                            const std::string v = fmt::format("{}", n.value);
                            line(depth, fmt::format("number {}{}{}", n.text, v == n.text ? "" : " = " + v, at(n.span)));
                          },
                          [&](const String& s) { line(depth, fmt::format("string {}{}", text::quoted(s.value, text::ControlBytes::hex), at(s.span))); },
                          [&](const Call& c) { call(depth, c); },
                          [&](const Negate& n) {
                            line(depth, fmt::format("negate{}", at(n.span)));
                            expr(depth + 1, *n.operand);
                          },
                          [&](const Binary& b) {
                            line(depth, fmt::format("binary {}{}", static_cast<char>(b.op), at(b.span)));
                            expr(depth + 1, *b.lhs);
                            expr(depth + 1, *b.rhs);
                          }},
               e.node);
  }

  void call(int depth, const Call& c) {
    line(depth, fmt::format("call {}{}{}", c.callee.name, c.has_parens ? "()" : "", at(c.span)));
    for (const Arg& a : c.args) arg(depth + 1, a);
  }

  void arg(int depth, const Arg& a) {
    if (a.kind == ArgKind::positional) {
      line(depth, fmt::format("arg positional{}", at(a.span)));
    } else {
      line(depth, fmt::format("arg {} {}{}", a.name.name, kind_name(a.kind), at(a.span)));
      ident(depth + 1, "name", a.name);
    }
    expr(depth + 1, a.value);
  }

  void block(int depth, const Block& b) {
    line(depth, fmt::format("block{}", at(b.span)));
    for (const Arg& a : b.settings) arg(depth + 1, a);
  }

  void statement(int depth, const Statement& st) {
    const int d = depth + 1;
    std::visit(overloaded{[&](const EnvironmentDecl& s) {
                            line(depth, fmt::format("environment{}", at(s.span)));
                            ident(d, "name", s.name);
                            expr(d, s.value);
                          },
                          [&](const ExpertDecl& s) {
                            line(depth, fmt::format("expert{}", at(s.span)));
                            ident(d, "name", s.name);
                            expr(d, s.value);
                          },
                          [&](const WorldDecl& s) {
                            line(depth, fmt::format("world{}", at(s.span)));
                            ident(d, "name", s.name);
                            call(d, s.prior);
                          },
                          [&](const PolicyDecl& s) {
                            line(depth, fmt::format("policy{}", at(s.span)));
                            ident(d, "name", s.name);
                            call(d, s.prior);
                          },
                          [&](const CoupleDecl& s) {
                            line(depth, fmt::format("couple{}", at(s.span)));
                            ident(d, "name", s.name);
                            ident(d, "policy", s.policy);
                            ident(d, "world", s.world);
                            expr(d, s.value);
                          },
                          [&](const ScheduleDecl& s) {
                            line(depth, fmt::format("schedule{}", at(s.span)));
                            ident(d, "name", s.name);
                            expr(d, s.value);
                          },
                          [&](const InferDecl& s) {
                            line(depth, fmt::format("infer{}", at(s.span)));
                            ident(d, "approach", s.approach);
                            if (s.block) block(d, *s.block);
                          },
                          [&](const PlanDecl& s) {
                            line(depth, fmt::format("plan{}", at(s.span)));
                            for (const Call& c : s.planners) call(d, c);
                          },
                          [&](const ExperimentDecl& s) {
                            line(depth, fmt::format("experiment{}", at(s.span)));
                            block(d, s.block);
                          },
                          [&](const SweepDecl& s) {
                            line(depth, fmt::format("sweep{}", at(s.span)));
                            for (const SweepAxis& a : s.axes) {
                              line(d, fmt::format("axis {}{}", a.text(), at(a.span)));
                              for (const Expr& v : a.values) expr(d + 1, v);
                            }
                          },
                          [&](const IncludeDecl& s) {
                            line(depth, fmt::format("include{}", at(s.span)));
                            line(d, fmt::format("string {}{}", text::quoted(s.path.value, text::ControlBytes::hex), at(s.path.span)));
                            if (s.file == kNoFile || s.file >= sources_.size()) {
                              line(d, "file none");
                              return;
                            }
                            line(d, fmt::format("file {}", text::quoted(sources_.name(s.file), text::ControlBytes::hex)));
                            for (const Statement& inner : s.statements) statement(d + 1, inner);
                          }},
               st.node);
  }

  const SourceManager& sources_;
  TreeOptions options_;
  std::string out_;
};

// ---- .ppl formatting ------------------------------------------------------------------------

/// Binding strength: + - 1, * / 2, unary minus 3, ^ 4, atoms 5.
int precedence(const Expr& e) {
  if (const auto* b = e.as<Binary>()) {
    switch (b->op) {
      case BinaryOp::add:
      case BinaryOp::sub: return 1;
      case BinaryOp::mul:
      case BinaryOp::div: return 2;
      case BinaryOp::pow: return 4;
    }
  }
  if (e.as<Negate>()) return 3;
  return 5;
}

void format_expr_into(std::string& out, const Expr& e);

void format_operand(std::string& out, const Expr& e, int min_precedence) {
  const bool parens = precedence(e) < min_precedence;
  if (parens) out += '(';
  format_expr_into(out, e);
  if (parens) out += ')';
}

void format_args_into(std::string& out, const std::vector<Arg>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (i) out += ", ";
    const Arg& a = args[i];
    if (a.kind != ArgKind::positional) out += fmt::format("{} {} ", a.name.name, kind_name(a.kind));
    format_expr_into(out, a.value);
  }
}

void format_call_into(std::string& out, const Call& c) {
  out += c.callee.name;
  if (!c.has_parens) return;
  out += '(';
  format_args_into(out, c.args);
  out += ')';
}

void format_expr_into(std::string& out, const Expr& e) {
  std::visit(overloaded{[&](const Number& n) { out += n.text; },
                        [&](const String& s) { out += quote_string(s.value); },
                        [&](const Call& c) { format_call_into(out, c); },
                        [&](const Negate& n) {
                          out += '-';
                          // -(-x) rather than --x, for the reader; the tree is the same.
                          format_operand(out, *n.operand, n.operand->as<Negate>() ? 4 : 3);
                        },
                        [&](const Binary& b) {
                          int lhs_min = 1, rhs_min = 2;
                          if (b.op == BinaryOp::mul || b.op == BinaryOp::div) lhs_min = 2, rhs_min = 3;
                          if (b.op == BinaryOp::pow) lhs_min = 5, rhs_min = 3;
                          format_operand(out, *b.lhs, lhs_min);
                          out += fmt::format(" {} ", static_cast<char>(b.op));
                          format_operand(out, *b.rhs, rhs_min);
                        }},
             e.node);
}

void format_block_into(std::string& out, const Block& b) {
  if (b.settings.empty()) {
    out += "{}";
    return;
  }
  out += "{\n";
  for (const Arg& a : b.settings) {
    out += fmt::format("  {} {} ", a.name.name, kind_name(a.kind));
    format_expr_into(out, a.value);
    out += ";\n";
  }
  out += '}';
}

}  // namespace

std::string print_tree(const ast::Spec& spec, const SourceManager& sources, const TreeOptions& options) {
  return TreePrinter(sources, options).print(spec);
}

std::string quote_string(std::string_view value) { return text::quoted(value); }

std::string format_expr(const ast::Expr& expr) {
  std::string out;
  format_expr_into(out, expr);
  return out;
}

std::string format_call(const ast::Call& call) {
  std::string out;
  format_call_into(out, call);
  return out;
}

std::string format_statement(const ast::Statement& statement) {
  std::string out;
  std::visit(overloaded{[&](const EnvironmentDecl& s) {
                          out = fmt::format("environment {} = {};", s.name.name, format_expr(s.value));
                        },
                        [&](const ExpertDecl& s) { out = fmt::format("expert {} = {};", s.name.name, format_expr(s.value)); },
                        [&](const WorldDecl& s) { out = fmt::format("world {} ~ {};", s.name.name, format_call(s.prior)); },
                        [&](const PolicyDecl& s) { out = fmt::format("policy {} ~ {};", s.name.name, format_call(s.prior)); },
                        [&](const CoupleDecl& s) {
                          out = fmt::format("couple {}({} | {}) = {};", s.name.name, s.policy.name, s.world.name,
                                            format_expr(s.value));
                        },
                        [&](const ScheduleDecl& s) {
                          out = fmt::format("schedule {} = {};", s.name.name, format_expr(s.value));
                        },
                        [&](const InferDecl& s) {
                          out = "infer " + s.approach.name;
                          if (s.block) {
                            out += ' ';
                            format_block_into(out, *s.block);
                          } else {
                            out += ';';
                          }
                        },
                        [&](const PlanDecl& s) {
                          out = "plan ";
                          for (std::size_t i = 0; i < s.planners.size(); ++i) {
                            if (i) out += ", ";
                            format_call_into(out, s.planners[i]);
                          }
                          out += ';';
                        },
                        [&](const ExperimentDecl& s) {
                          out = "experiment ";
                          format_block_into(out, s.block);
                        },
                        [&](const SweepDecl& s) {
                          out = "sweep {";
                          for (const SweepAxis& a : s.axes) {
                            out += fmt::format("\n  {} = ", a.text());
                            for (std::size_t i = 0; i < a.values.size(); ++i) {
                              if (i) out += ", ";
                              format_expr_into(out, a.values[i]);
                            }
                            out += ';';
                          }
                          out += s.axes.empty() ? "}" : "\n}";
                        },
                        [&](const IncludeDecl& s) { out = fmt::format("include {};", quote_string(s.path.value)); }},
             statement.node);
  return out;
}

std::string format_spec(const ast::Spec& spec) {
  std::string out;
  for (const Statement& s : spec.statements) {
    out += format_statement(s);
    out += '\n';
  }
  return out;
}

}  // namespace ppi::lang
