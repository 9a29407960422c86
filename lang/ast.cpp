#include "lang/ast.hpp"

namespace ppi::lang::ast {

Span Expr::span() const {
  return std::visit([](const auto& n) { return n.span; }, node);
}

Span Statement::span() const {
  return std::visit([](const auto& n) { return n.span; }, node);
}

std::string_view Statement::keyword() const { return kStatementKeywords[node.index()]; }

namespace {

const Arg* find_named(const std::vector<Arg>& args, std::string_view key) {
  for (const Arg& a : args)
    if (a.kind != ArgKind::positional && a.name.name == key) return &a;
  return nullptr;
}

void flatten_into(const std::vector<Statement>& statements, std::vector<const Statement*>& out) {
  for (const Statement& s : statements) {
    if (const auto* inc = s.as<IncludeDecl>())
      flatten_into(inc->statements, out);
    else
      out.push_back(&s);
  }
}

}  // namespace

const Arg* Call::find(std::string_view key) const { return find_named(args, key); }

std::size_t Call::positional_count() const {
  std::size_t n = 0;
  for (const Arg& a : args) n += a.kind == ArgKind::positional ? 1 : 0;
  return n;
}

const Arg* Block::find(std::string_view key) const { return find_named(settings, key); }

std::vector<const Statement*> flatten(const Spec& spec) {
  std::vector<const Statement*> out;
  flatten_into(spec.statements, out);
  return out;
}

}  // namespace ppi::lang::ast
