#include "stdlib/policy_graph_file.hpp"

#include <fmt/format.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"

namespace ppi {
namespace {

// The one entry of row `row` that is 1 (a deterministic distribution), or −1.
template <class Row>
int one_hot(const Row& row) {
  int at = -1;
  for (Eigen::Index i = 0; i < row.size(); ++i) {
    if (row[i] == 0.0) continue;
    if (row[i] != 1.0 || at >= 0) return -1;
    at = static_cast<int>(i);
  }
  return at;
}

struct Word {
  std::string_view text;
  int col = 0;  // 1-based
};

// The whitespace-separated words of one line (spaces and tabs; a trailing '\r' is ignored).
std::vector<Word> split_words(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<Word> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back({line.substr(start, i - start), static_cast<int>(start) + 1});
  }
  return out;
}

class PgReader {
 public:
  PgReader(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  [[noreturn]] void fail(int line, int col, const std::string& message) const {
    throw InputError(SourcePos{name_, line, col}, message, source_line_of(text_, line));
  }

  // A whole number ≥ 0 (digits only); `what` ("a node ID") and `noun` ("node ID") name it in errors.
  int number(const Word& w, int line, std::string_view what, std::string_view noun) const {
    int value = 0;
    const char* first = w.text.data();
    const char* last = first + w.text.size();
    bool digits = !w.text.empty();
    for (char c : w.text) digits = digits && c >= '0' && c <= '9';
    if (!digits) fail(line, w.col, fmt::format("expected {} (a whole number ≥ 0), found '{}'", what, w.text));
    const auto [end, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || end != last) fail(line, w.col, fmt::format("{} {} is too large", noun, w.text));
    return value;
  }

 private:
  std::string_view text_;
  const std::string& name_;
};

struct NodeLine {
  int id = 0, action = 0, line = 0, id_col = 0;
  std::vector<int> next;  // −1: '-'
  std::vector<int> next_col;
};

}  // namespace

std::string to_policy_graph_text(const Fsc& fsc, const Pomdp* pomdp) {
  const int N = fsc.num_nodes(), Z = fsc.num_observations();
  if (pomdp) fsc.check_shape(pomdp->num_actions(), pomdp->num_observations());
  const int start = one_hot(fsc.start());
  if (start < 0) throw std::invalid_argument("a .pg policy graph needs a deterministic start node");
  std::vector<int> action(static_cast<std::size_t>(N));
  for (int n = 0; n < N; ++n) {
    action[static_cast<std::size_t>(n)] = one_hot(fsc.psi().row(n));
    if (action[static_cast<std::size_t>(n)] < 0)
      throw std::invalid_argument(fmt::format("a .pg policy graph needs one action per node, but node {} mixes actions", n));
  }
  // Node numbers in the file: the start node and node 0 swap.
  auto id = [&](int n) { return n == start ? 0 : n == 0 ? start : n; };
  std::vector<int> order(static_cast<std::size_t>(N));
  for (int n = 0; n < N; ++n) order[static_cast<std::size_t>(id(n))] = n;
  std::ostringstream out;
  for (int line = 0; line < N; ++line) {
    const int n = order[static_cast<std::size_t>(line)];
    const int a = action[static_cast<std::size_t>(n)];
    out << line << ' ' << a << ' ';
    for (int o = 0; o < Z; ++o) {
      out << ' ';
      if (pomdp && !(Eigen::VectorXd(pomdp->O[static_cast<std::size_t>(a)].col(o)).sum() > 0)) {
        out << '-';
        continue;
      }
      const int m = one_hot(fsc.eta(a, o).row(n));
      if (m < 0)
        throw std::invalid_argument(fmt::format(
            "a .pg policy graph needs one successor per observation, but node {} moves at random after observation {}", n, o));
      out << id(m);
    }
    out << '\n';
  }
  return out.str();
}

Fsc read_policy_graph(std::string_view text, const std::string& name, int actions, int observations, int start_node) {
  if (actions < 1 || observations < 1)
    throw std::invalid_argument(fmt::format("a policy graph needs at least one action and one observation, not {} and {}",
                                            actions, observations));
  const PgReader r(text, name);
  std::vector<NodeLine> nodes;
  int line_no = 0, last_line = 1, last_col = 1;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, end - pos);
    ++line_no;
    pos = end + 1;
    const std::vector<Word> words = split_words(line);
    if (words.empty()) continue;
    last_line = line_no;
    last_col = words.back().col + static_cast<int>(words.back().text.size());
    NodeLine node;
    node.line = line_no;
    node.id_col = words[0].col;
    node.id = r.number(words[0], line_no, "a node ID", "node ID");
    if (words.size() < 2) r.fail(line_no, last_col, fmt::format("expected an action after node ID {}", node.id));
    node.action = r.number(words[1], line_no, "an action", "action");
    if (node.action >= actions)
      r.fail(line_no, words[1].col,
             fmt::format("action {} is out of range (the problem has {} action{})", node.action, actions, actions == 1 ? "" : "s"));
    const auto given = static_cast<int>(words.size()) - 2;
    if (given < observations)
      r.fail(line_no, last_col,
             fmt::format("expected {} successor nodes (one per observation), found {}", observations, given));
    if (given > observations)
      r.fail(line_no, words[static_cast<std::size_t>(observations) + 2].col,
             fmt::format("too many successor nodes: the problem has {} observation{}", observations,
                         observations == 1 ? "" : "s"));
    for (int o = 0; o < observations; ++o) {
      const Word& w = words[static_cast<std::size_t>(o) + 2];
      node.next_col.push_back(w.col);
      node.next.push_back(w.text == "-" || w.text == "X" ? -1 : r.number(w, line_no, "a successor node ID or '-'", "successor node ID"));
    }
    nodes.push_back(std::move(node));
  }
  if (nodes.empty()) r.fail(last_line, 1, "file is empty: expected one line per node (ID ACTION NEXT_0 ... NEXT_{|O|-1})");

  const int N = static_cast<int>(nodes.size());
  std::vector<int> line_of(static_cast<std::size_t>(N), 0);  // which entry of `nodes` defines ID n
  std::vector<int> entry_of(static_cast<std::size_t>(N), -1);
  for (int k = 0; k < N; ++k) {
    const NodeLine& node = nodes[static_cast<std::size_t>(k)];
    if (node.id >= N)
      r.fail(node.line, node.id_col,
             fmt::format("node ID {} is out of range: the file defines {} node{}, numbered 0 to {}", node.id, N,
                         N == 1 ? "" : "s", N - 1));
    if (entry_of[static_cast<std::size_t>(node.id)] >= 0)
      r.fail(node.line, node.id_col,
             fmt::format("node {} is defined twice (first on line {})", node.id, line_of[static_cast<std::size_t>(node.id)]));
    entry_of[static_cast<std::size_t>(node.id)] = k;
    line_of[static_cast<std::size_t>(node.id)] = node.line;
  }
  std::vector<int> action(static_cast<std::size_t>(N));
  std::vector<std::vector<int>> next(static_cast<std::size_t>(N));
  for (const NodeLine& node : nodes) {
    action[static_cast<std::size_t>(node.id)] = node.action;
    std::vector<int>& row = next[static_cast<std::size_t>(node.id)];
    for (int o = 0; o < observations; ++o) {
      const int m = node.next[static_cast<std::size_t>(o)];
      if (m >= N)
        r.fail(node.line, node.next_col[static_cast<std::size_t>(o)],
               fmt::format("successor node {} is not defined (the file defines nodes 0 to {})", m, N - 1));
      row.push_back(m < 0 ? node.id : m);
    }
  }
  if (start_node < 0 || start_node >= N)
    throw UsageError(fmt::format("{}: start node {} is not a node of the policy graph (it has nodes 0 to {})", name,
                                 start_node, N - 1));
  return Fsc::deterministic(actions, action, next, start_node);
}

Fsc read_policy_graph_file(const std::string& path, int actions, int observations, int start_node) {
  const auto text = read_file(path);
  if (!text) throw UsageError(fmt::format("cannot open policy graph file '{}'", path));
  return read_policy_graph(*text, path, actions, observations, start_node);
}

}  // namespace ppi
