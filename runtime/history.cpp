#include "runtime/history.hpp"

#include <nlohmann/json.hpp>

#include <istream>
#include <limits>
#include <ostream>

#include "runtime/diagnostic.hpp"

namespace ppi {

std::string to_string(Source s) { return s == Source::agent ? "agent" : "expert"; }

int Dataset::num_steps() const {
  int n = 0;
  for (const auto& h : histories) n += h.size();
  return n;
}

int Dataset::num_steps(Source s) const {
  int n = 0;
  for (const auto& h : histories)
    if (h.source == s) n += h.size();
  return n;
}

Dataset Dataset::only(Source s) const {
  Dataset d;
  for (const auto& h : histories)
    if (h.source == s) d.histories.push_back(h);
  return d;
}

void Dataset::write_jsonl(std::ostream& out) const {
  for (const auto& h : histories) {
    nlohmann::json j;
    j["source"] = to_string(h.source);
    auto& a = j["actions"] = nlohmann::json::array();
    auto& o = j["observations"] = nlohmann::json::array();
    auto& r = j["rewards"] = nlohmann::json::array();
    for (const auto& s : h.steps) {
      a.push_back(s.action);
      o.push_back(s.observation);
      r.push_back(s.reward);
    }
    out << j.dump() << '\n';
  }
}

Dataset Dataset::read_jsonl(std::istream& in, const std::string& name) {
  Dataset d;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto fail = [&](const std::string& msg, int col = 1) { throw InputError({name, lineno, col}, msg, line); };
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      fail(std::string("malformed JSON: ") + e.what(), static_cast<int>(e.byte));
    } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double (no position)
      fail(std::string("malformed JSON: ") + e.what());
    }
    if (!j.is_object()) fail("a history must be a JSON object");
    History h;
    if (j.contains("source") && !j["source"].is_string()) fail("source must be a string: \"agent\" or \"expert\"");
    const std::string src = j.value("source", "agent");
    if (src == "agent") h.source = Source::agent;
    else if (src == "expert") h.source = Source::expert;
    else fail("source must be \"agent\" or \"expert\", not \"" + src + "\"");
    for (const char* key : {"actions", "observations", "rewards"})
      if (!j.contains(key) || !j[key].is_array()) fail(std::string("missing array \"") + key + "\"");
    const auto &a = j["actions"], &o = j["observations"], &r = j["rewards"];
    if (a.size() != o.size() || a.size() != r.size()) fail("actions, observations and rewards differ in length");
    for (std::size_t t = 0; t < a.size(); ++t) {
      if (!a[t].is_number_integer() || !o[t].is_number_integer() || !r[t].is_number())
        fail("step " + std::to_string(t) + " is not (integer, integer, number)");
      const auto in_range = [](const nlohmann::json& v) {  // an index that fits an int (no silent wrap-around)
        return v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                                      : v.get<std::int64_t>() >= 0 && v.get<std::int64_t>() <= std::numeric_limits<int>::max();
      };
      if (!in_range(a[t]) || !in_range(o[t])) fail("step " + std::to_string(t) + " has a negative or too large index");
      h.steps.push_back({a[t].get<int>(), o[t].get<int>(), r[t].get<double>()});
    }
    d.histories.push_back(std::move(h));
  }
  return d;
}

}  // namespace ppi
