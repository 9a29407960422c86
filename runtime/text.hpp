#pragma once
// Small text helpers shared by the printers (spec, registry, factor graph, inference program).
#include <string>
#include <string_view>

namespace ppi::text {

/// `value` as a double-quoted string literal with \" \\ \n \t \r escaped (the spec language's form).
std::string quoted(std::string_view value);

/// `value` with & < > " written as HTML character references.
std::string html_escaped(std::string_view value);

/// Display width of UTF-8 text: one column per code point.
std::size_t display_width(std::string_view s);

/// `s` padded with spaces on the right to `width` display columns.
std::string pad_right(std::string_view s, std::size_t width);

}  // namespace ppi::text
