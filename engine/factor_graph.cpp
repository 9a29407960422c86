#include "engine/factor_graph.hpp"

#include <fmt/format.h>

#include "runtime/text.hpp"

#include <algorithm>

namespace ppi {

namespace {

std::size_t width(std::string_view s) { return text::display_width(s); }
std::string pad(std::string_view s, std::size_t w) { return text::pad_right(s, w); }

std::string dot_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

const GraphVariable* FactorGraph::variable(std::string_view id) const {
  for (const GraphVariable& v : variables)
    if (v.id == id) return &v;
  return nullptr;
}

const GraphFactor* FactorGraph::factor(FactorRole role) const {
  for (const GraphFactor& f : factors)
    if (f.role == role) return &f;
  return nullptr;
}

const Value* FactorGraph::schedule(std::string_view name) const {
  for (const auto& [n, v] : schedules)
    if (n == name) return &v;
  return nullptr;
}

std::string FactorGraph::scale_text() const {
  const GraphFactor* f = factor(FactorRole::coupling);
  if (!f || !f->scale) return "";
  std::string out;
  const Value* v = &*f->scale;
  for (int guard = 0; v && v->type == Value::Type::reference && guard < 64; ++guard) {
    out += fmt::format("{} = ", v->text);
    v = schedule(v->text);
  }
  return v ? out + format_value(*v) : out + "?";
}

std::string FactorGraph::to_text() const {
  std::string out = "variables:\n";
  std::size_t w = 0;
  for (const GraphVariable& v : variables) w = std::max(w, width(v.name));
  for (const GraphVariable& v : variables)
    out += fmt::format("  {}  {}  {}\n", pad(v.name, w), v.role == VariableRole::latent ? "latent  " : "observed", v.meaning);
  out += "factors:\n";
  std::size_t fw = 0;
  for (const GraphFactor& f : factors) fw = std::max(fw, width(f.name));
  for (const GraphFactor& f : factors) {
    std::string what = f.meaning;
    if (f.entry) {
      switch (f.role) {
        case FactorRole::world_prior: what = fmt::format("{}: {} ~ {}", f.meaning, f.declaration, format_call(*f.entry)); break;
        case FactorRole::policy_prior: what = fmt::format("{}: {} ~ {}", f.meaning, f.declaration, format_call(*f.entry)); break;
        case FactorRole::coupling: what = fmt::format("{}: {} = {}", f.meaning, f.declaration, format_call(*f.entry)); break;
        default: break;
      }
    }
    out += fmt::format("  {}  {}\n", pad(f.name, fw), what);
    if (f.role == FactorRole::coupling && f.scale) out += fmt::format("  {}  a_k: {}\n", pad("", fw), scale_text());
  }
  out += "data:\n";
  out += fmt::format("  D_a  the agent acting in environment {} = {}\n", environment.name, format_call(environment.value));
  out += fmt::format("  D_e  expert {} = {}\n", expert.name, format_call(expert.value));
  if (!planners.empty()) {
    out += "plan(M):\n";
    for (const ResolvedCall& p : planners) out += fmt::format("  {}\n", format_call(p));
  }
  return out;
}

std::string FactorGraph::to_dot() const {
  std::string out = "graph factor_graph {\n";
  out += "  // Fig. 1(b) of Doshi-Velez et al. (NIPS 2010): variables are ellipses, observed ones shaded;\n";
  out += "  // factors are boxes.\n";
  out += "  node [fontname=\"Helvetica\"];\n";
  for (const GraphVariable& v : variables) {
    out += fmt::format("  {} [shape=ellipse{}, label=\"{}\", tooltip=\"{}\"];\n", v.id,
                       v.role == VariableRole::observed ? ", style=filled, fillcolor=\"#dddddd\"" : "", dot_escape(v.name),
                       dot_escape(v.meaning));
  }
  for (const GraphFactor& f : factors) {
    std::string label = f.name;
    if (f.entry) label += "\\n" + f.entry->entry;
    if (f.role == FactorRole::coupling && f.scale) label += "\\na_k: " + dot_escape(scale_text());
    out += fmt::format("  {} [shape=box, style=filled, fillcolor=\"#ffffff\", label=\"{}\", tooltip=\"{}\"];\n", f.id,
                       label, dot_escape(f.entry ? format_call(*f.entry) : f.meaning));
    for (const std::string& v : f.variables) out += fmt::format("  {} -- {};\n", f.id, v);
  }
  out += "}\n";
  return out;
}

nlohmann::json FactorGraph::to_json() const {
  nlohmann::json vars = nlohmann::json::array(), facs = nlohmann::json::array();
  for (const GraphVariable& v : variables)
    vars.push_back({{"id", v.id}, {"name", v.name}, {"role", v.role == VariableRole::latent ? "latent" : "observed"}, {"meaning", v.meaning}});
  for (const GraphFactor& f : factors) {
    nlohmann::json j = {{"id", f.id}, {"name", f.name}, {"variables", f.variables}, {"meaning", f.meaning}};
    if (!f.declaration.empty()) j["declaration"] = f.declaration;
    if (f.entry) j["entry"] = format_call(*f.entry);
    if (f.scale) j["scale"] = scale_text();
    facs.push_back(j);
  }
  nlohmann::json planners_json = nlohmann::json::array();
  for (const ResolvedCall& p : planners) planners_json.push_back(format_call(p));
  return {{"variables", vars},
          {"factors", facs},
          {"environment", {{"name", environment.name}, {"value", format_call(environment.value)}}},
          {"expert", {{"name", expert.name}, {"value", format_call(expert.value)}}},
          {"planners", planners_json},
          {"inference", format_call(inference)},
          {"experiment", format_call(experiment)}};
}

}  // namespace ppi
