#include "runtime/diagnostic.hpp"

#include <fmt/format.h>

namespace ppi {

std::string render_diagnostic(const SourcePos& pos, std::string_view severity, std::string_view message,
                              std::string_view source_line) {
  std::string out = fmt::format("{}:{}:{}: {}: {}", pos.file, pos.line, pos.col, severity, message);
  if (!source_line.empty() || pos.line > 0) {
    // Tabs are kept in the caret line so the caret sits under the right byte in a terminal.
    std::string caret;
    for (int i = 1; i < pos.col && i - 1 < static_cast<int>(source_line.size()); ++i)
      caret += source_line[static_cast<std::size_t>(i - 1)] == '\t' ? '\t' : ' ';
    if (pos.col - 1 > static_cast<int>(source_line.size()))
      caret.append(static_cast<std::size_t>(pos.col - 1) - source_line.size(), ' ');
    out += fmt::format("\n  {}\n  {}^", source_line, caret);
  }
  return out;
}

std::string_view source_line_of(std::string_view text, int line) {
  if (line < 1) return {};
  std::size_t start = 0;
  for (int l = 1; l < line; ++l) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) return {};
    start = nl + 1;
  }
  std::size_t end = text.find('\n', start);
  std::string_view s = text.substr(start, end == std::string_view::npos ? text.size() - start : end - start);
  if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
  return s;
}

InputError::InputError(SourcePos pos, std::string message, std::string_view source_line)
    : std::runtime_error(render_diagnostic(pos, "error", message, source_line)),
      pos_(std::move(pos)),
      message_(std::move(message)) {}

}  // namespace ppi
