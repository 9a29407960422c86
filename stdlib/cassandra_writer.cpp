// Writer for Cassandra's .POMDP format: canonical text that read_cassandra reads back exactly.
#include <fmt/format.h>

#include <algorithm>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

#include "stdlib/cassandra.hpp"
#include "stdlib/cassandra_detail.hpp"

namespace ppi {
namespace {

using namespace cassandra_detail;

/// Shortest decimal text that reads back as the same double (at most 17 significant digits).
std::string num(double v) {
  if (v == 0.0) return "0";  // also turns -0 into 0
  return fmt::format("{}", v);
}

/// `states: 3` for names "0".."2" (what a count declaration reads back as), else the name list.
void write_names(std::ostream& out, const char* keyword, const char* kind, const std::vector<std::string>& names) {
  if (is_plain_numbering(names)) {
    out << keyword << ": " << names.size() << '\n';
    return;
  }
  std::unordered_set<std::string> seen;
  out << keyword << ':';
  for (const auto& n : names) {
    if (!is_valid_name(n))
      throw std::invalid_argument(fmt::format("{} name '{}' cannot be written in the .POMDP format", kind, n));
    if (!seen.insert(n).second) throw std::invalid_argument(fmt::format("{} name '{}' occurs twice", kind, n));
    out << ' ' << n;
  }
  out << '\n';
}

/// Writes one action's T or O (rows × cols, given row by row) either as a whole matrix — as
/// `identity` / `uniform` when it is exactly that — or as single `X: a : r : c p` entries.
template <class RowFn>
void write_matrix(std::ostream& out, char tag, const std::string& action, int rows, int cols,
                  const std::vector<std::string>& row_names, const std::vector<std::string>& col_names,
                  RowFn&& row_entries, bool allow_identity) {
  std::vector<std::vector<std::pair<int, double>>> data(static_cast<std::size_t>(rows));
  std::size_t nnz = 0;
  for (int r = 0; r < rows; ++r) {
    row_entries(r, data[static_cast<std::size_t>(r)]);
    nnz += data[static_cast<std::size_t>(r)].size();
  }
  bool identity = allow_identity && rows == cols, uniform = true;
  const double u = 1.0 / cols;
  for (int r = 0; r < rows; ++r) {
    const auto& row = data[static_cast<std::size_t>(r)];
    if (row.size() != 1 || row[0].first != r || row[0].second != 1.0) identity = false;
    if (row.size() != static_cast<std::size_t>(cols)) uniform = false;
    for (const auto& e : row)
      if (e.second != u) uniform = false;
  }
  if (identity || uniform) {
    out << tag << ": " << action << '\n' << (identity ? "identity" : "uniform") << "\n\n";
    return;
  }
  const double cells = static_cast<double>(rows) * cols;
  if (cells <= 1024 || static_cast<double>(nnz) * 2 >= cells) {
    out << tag << ": " << action << '\n';
    std::vector<double> dense(static_cast<std::size_t>(cols));
    for (int r = 0; r < rows; ++r) {
      std::fill(dense.begin(), dense.end(), 0.0);
      for (const auto& [c, v] : data[static_cast<std::size_t>(r)]) dense[static_cast<std::size_t>(c)] = v;
      for (int c = 0; c < cols; ++c) out << (c ? " " : "") << num(dense[static_cast<std::size_t>(c)]);
      out << '\n';
    }
    out << '\n';
    return;
  }
  for (int r = 0; r < rows; ++r)
    for (const auto& [c, v] : data[static_cast<std::size_t>(r)])
      out << tag << ": " << action << " : " << row_names[static_cast<std::size_t>(r)] << " : "
          << col_names[static_cast<std::size_t>(c)] << ' ' << num(v) << '\n';
  out << '\n';
}

}  // namespace

void write_cassandra(std::ostream& out, const Pomdp& pomdp) {
  pomdp.validate();
  const int S = pomdp.num_states(), A = pomdp.num_actions(), Z = pomdp.num_observations();
  if (S > kMaxCount || A > kMaxCount || Z > kMaxCount)
    throw std::invalid_argument("the POMDP is too large for the .POMDP reader");

  out << "# Written by ppi (Cassandra .POMDP format).\n";
  out << "discount: " << num(pomdp.discount) << '\n';
  out << "values: reward\n";
  write_names(out, "states", "state", pomdp.state_names);
  write_names(out, "actions", "action", pomdp.action_names);
  write_names(out, "observations", "observation", pomdp.observation_names);
  out << "\nstart:\n";
  for (int s = 0; s < S; ++s) out << (s ? " " : "") << num(pomdp.start[s]);
  out << "\n\n";

  const auto& sn = pomdp.state_names;
  const auto& on = pomdp.observation_names;
  for (int a = 0; a < A; ++a) {
    const auto& T = pomdp.T[static_cast<std::size_t>(a)];
    write_matrix(
        out, 'T', pomdp.action_names[static_cast<std::size_t>(a)], S, S, sn, sn,
        [&](int r, std::vector<std::pair<int, double>>& row) {
          for (TransitionMatrix::InnerIterator it(T, r); it; ++it)
            if (it.value() != 0.0) row.emplace_back(static_cast<int>(it.col()), it.value());
        },
        true);
  }
  for (int a = 0; a < A; ++a) {
    // O is column-major (one column per observation); a row-major copy gives the rows s' → o.
    const Eigen::SparseMatrix<double, Eigen::RowMajor> O = pomdp.O[static_cast<std::size_t>(a)];
    write_matrix(
        out, 'O', pomdp.action_names[static_cast<std::size_t>(a)], S, Z, sn, on,
        [&](int r, std::vector<std::pair<int, double>>& row) {
          for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(O, r); it; ++it)
            if (it.value() != 0.0) row.emplace_back(static_cast<int>(it.col()), it.value());
        },
        false);
  }
  for (int a = 0; a < A; ++a)
    for (int s = 0; s < S; ++s)
      if (pomdp.R(s, a) != 0.0)
        out << "R: " << pomdp.action_names[static_cast<std::size_t>(a)] << " : " << sn[static_cast<std::size_t>(s)]
            << " : * : * " << num(pomdp.R(s, a)) << '\n';
}

std::string to_cassandra(const Pomdp& pomdp) {
  std::ostringstream out;
  write_cassandra(out, pomdp);
  return out.str();
}

}  // namespace ppi
