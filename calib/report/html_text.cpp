#include "calib/report/html_text.hpp"

#include <algorithm>
#include <vector>

namespace gyrogate::calib {

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string markdown_to_html(std::string_view markdown) {
  // Split into lines, then into blocks at blank lines.
  std::vector<std::vector<std::string_view>> blocks(1);
  while (!markdown.empty()) {
    const std::size_t nl = markdown.find('\n');
    std::string_view line = markdown.substr(0, nl);
    markdown.remove_prefix(nl == std::string_view::npos ? markdown.size() : nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const bool blank = line.find_first_not_of(" \t") == std::string_view::npos;
    if (blank) {
      if (!blocks.back().empty()) blocks.emplace_back();
    } else {
      blocks.back().push_back(line);
    }
  }
  auto trim = [](std::string_view s) {
    const std::size_t b = s.find_first_not_of(" \t");
    if (b == std::string_view::npos) return std::string_view{};
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
  };
  auto cells = [&](std::string_view row) {
    row = trim(row);
    if (!row.empty() && row.front() == '|') row.remove_prefix(1);
    if (!row.empty() && row.back() == '|') row.remove_suffix(1);
    std::vector<std::string_view> out;
    for (;;) {
      const std::size_t bar = row.find('|');
      out.push_back(trim(row.substr(0, bar)));
      if (bar == std::string_view::npos) break;
      row.remove_prefix(bar + 1);
    }
    return out;
  };
  auto is_separator = [&](std::string_view row) {
    for (std::string_view c : cells(row)) {
      if (c.empty() || c.find_first_not_of("-: ") != std::string_view::npos) return false;
    }
    return true;
  };
  std::string html;
  for (const auto& block : blocks) {
    if (block.empty()) continue;
    const bool table = std::all_of(block.begin(), block.end(),
                                   [&](std::string_view l) { return trim(l).starts_with('|'); });
    const bool list = std::all_of(block.begin(), block.end(),
                                  [&](std::string_view l) { return trim(l).starts_with("- "); });
    if (table) {
      html += "<table>\n";
      std::size_t first_body = 0;
      if (block.size() >= 2 && is_separator(block[1])) {
        html += "<thead><tr>";
        for (std::string_view c : cells(block[0])) html += "<th>" + html_escape(c) + "</th>";
        html += "</tr></thead>\n";
        first_body = 2;
      }
      html += "<tbody>\n";
      for (std::size_t i = first_body; i < block.size(); ++i) {
        html += "<tr>";
        for (std::string_view c : cells(block[i])) html += "<td>" + html_escape(c) + "</td>";
        html += "</tr>\n";
      }
      html += "</tbody>\n</table>\n";
    } else if (list) {
      html += "<ul>\n";
      for (std::string_view l : block) html += "<li>" + html_escape(trim(l).substr(2)) + "</li>\n";
      html += "</ul>\n";
    } else {
      html += "<p>";
      for (std::size_t i = 0; i < block.size(); ++i) {
        if (i > 0) html += ' ';
        html += html_escape(trim(block[i]));
      }
      html += "</p>\n";
    }
  }
  return html;
}

}  // namespace gyrogate::calib
