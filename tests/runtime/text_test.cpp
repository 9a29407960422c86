#include "runtime/text.hpp"

#include <catch2/catch.hpp>
#include <string>

using namespace ppi;

TEST_CASE("quoted escapes quotes, backslashes and the named control bytes, the others as asked", "[text]") {
  CHECK(text::quoted("a\"b\\c") == "\"a\\\"b\\\\c\"");
  CHECK(text::quoted("x\ny\tz\r") == "\"x\\ny\\tz\\r\"");
  const std::string bell_and_delete = std::string("a\x07") + "b\x7f";
  CHECK(text::quoted(bell_and_delete) == "\"" + bell_and_delete + "\"");
  CHECK(text::quoted(bell_and_delete, text::ControlBytes::hex) == "\"a\\x07b\\x7f\"");
  CHECK(text::quoted("\n", text::ControlBytes::hex) == "\"\\n\"");  // a named escape stays named
  CHECK(text::quoted("héllo", text::ControlBytes::hex) == "\"héllo\"");  // UTF-8 bytes are not control bytes
}

TEST_CASE("html_escaped writes the four special characters as references", "[text]") {
  CHECK(text::html_escaped("<a href=\"x\">&</a>") == "&lt;a href=&quot;x&quot;&gt;&amp;&lt;/a&gt;");
}

TEST_CASE("display width counts code points and pad_right pads to it", "[text]") {
  CHECK(text::display_width("abc") == 3);
  CHECK(text::display_width("±σ") == 2);
  CHECK(text::pad_right("σ", 3) == "σ  ");
  CHECK(text::without_bom("\xEF\xBB\xBFspec") == "spec");
  CHECK(text::without_bom("spec") == "spec");
}
