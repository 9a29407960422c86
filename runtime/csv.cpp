#include "runtime/csv.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace ppi {

double csv_number(const std::map<std::string, std::string>& row, const std::string& key, const std::string& where, double missing) {
  const auto it = row.find(key);
  if (it == row.end() || it->second.empty()) return missing;
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used != it->second.size()) throw std::invalid_argument("trailing text");
    return v;
  } catch (const std::exception&) {
    throw std::runtime_error(fmt::format("{}: column {} holds '{}', not a number", where, key, it->second));
  }
}

std::vector<std::map<std::string, std::string>> read_csv_rows(const std::string& text, const std::string& name) {
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<std::string> header;
  std::size_t pos = 0;
  int line_no = 0;
  const auto split = [](const std::string& line) {
    std::vector<std::string> f;
    std::size_t a = 0;
    while (true) {
      const std::size_t b = line.find(',', a);
      f.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    return f;
  };
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // torn last line
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    std::vector<std::string> f = split(line);
    if (header.empty()) {
      header = std::move(f);
      continue;
    }
    if (f.size() != header.size())
      throw std::runtime_error(fmt::format("{}:{}: {} fields where the header has {}", name, line_no, f.size(), header.size()));
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < f.size(); ++i) row[header[i]] = std::move(f[i]);
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace ppi
