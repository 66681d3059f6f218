// Text for an HTML page: characters escaped, and the Markdown subset our tables are written in
// turned into HTML. Pure; any thread.
#pragma once

#include <string>
#include <string_view>

namespace gyrogate::calib {

// & < > " ' replaced by their character references.
[[nodiscard]] std::string html_escape(std::string_view text);

// The Markdown subset our tables are written in, as HTML: blocks separated by blank lines; a
// block whose lines all start with '|' is a table (first row the header when the second is a
// |---| separator), a block whose lines all start with "- " a list, any other block a paragraph.
// All text is escaped; no inline markup is interpreted.
[[nodiscard]] std::string markdown_to_html(std::string_view markdown);

}  // namespace gyrogate::calib
