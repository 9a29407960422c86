#pragma once
// Small text helpers shared by the printers (spec, registry, factor graph, inference program).
#include <string>
#include <string_view>

namespace ppi::text {

/// What quoted() does with the other control bytes (below 0x20, and 0x7f).
enum class ControlBytes {
  keep,  ///< as they are (the spec language's form)
  hex,   ///< as \xNN, for display (the syntax tree printer)
};

/// `value` as a double-quoted string literal with \" \\ \n \t \r escaped (the spec language's
/// form), the other control bytes as `control` says.
std::string quoted(std::string_view value, ControlBytes control = ControlBytes::keep);

/// `value` with & < > " written as HTML character references.
std::string html_escaped(std::string_view value);

/// `text` without a leading UTF-8 byte-order mark (EF BB BF), which editors on Windows write;
/// any other byte is kept.
std::string_view without_bom(std::string_view text);

/// Display width of UTF-8 text: one column per code point.
std::size_t display_width(std::string_view s);

/// `s` padded with spaces on the right to `width` display columns.
std::string pad_right(std::string_view s, std::size_t width);

}  // namespace ppi::text
