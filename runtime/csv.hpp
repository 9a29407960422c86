#pragma once
// Reading back the CSV files ppi writes (curves.csv, traces, saved weights): a header line, then
// rows of comma-separated fields without quoting.
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace ppi {

/// Splits a header-led CSV text into rows of fields keyed by the header's names (our files have
/// no quoted fields). A last line without its newline is dropped (a torn append).
std::vector<std::map<std::string, std::string>> read_csv_rows(const std::string& text, const std::string& name);

/// The number in column `key` of a read_csv_rows row; `missing` when the column is absent or
/// empty. Throws std::runtime_error naming `where` (file:line) when the field is not a number.
double csv_number(const std::map<std::string, std::string>& row, const std::string& key, const std::string& where,
                  double missing = std::numeric_limits<double>::quiet_NaN());

}  // namespace ppi
