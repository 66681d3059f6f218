#include "calib/report/svg_inline.hpp"

#include <cctype>
#include <map>
#include <set>

#include "calib/report/html_text.hpp"

namespace gyrogate::calib {

namespace {

bool id_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.';
}

}  // namespace

std::string inline_svg(std::string_view svg, std::string_view prefix, std::string_view title) {
  const std::size_t start = svg.find("<svg");
  svg.remove_prefix(start == std::string_view::npos ? 0 : start);
  std::set<std::string, std::less<>> ids;
  for (std::size_t pos = svg.find("id="); pos != std::string_view::npos;
       pos = svg.find("id=", pos + 3)) {
    if (pos == 0 || !std::isspace(static_cast<unsigned char>(svg[pos - 1]))) continue;
    if (pos + 3 >= svg.size()) break;
    const char quote = svg[pos + 3];
    if (quote != '\'' && quote != '"') continue;
    const std::size_t end = svg.find(quote, pos + 4);
    if (end == std::string_view::npos) break;
    ids.emplace(svg.substr(pos + 4, end - pos - 4));
  }
  std::map<std::string, int> emitted;
  std::string out;
  out.reserve(svg.size() + ids.size() * 16);
  for (std::size_t i = 0; i < svg.size(); ++i) {
    const char c = svg[i];
    if (c == 'i' && i > 0 && std::isspace(static_cast<unsigned char>(svg[i - 1])) &&
        svg.substr(i, 3) == "id=" && i + 3 < svg.size() &&
        (svg[i + 3] == '\'' || svg[i + 3] == '"')) {
      const char quote = svg[i + 3];
      const std::size_t end = svg.find(quote, i + 4);
      if (end == std::string_view::npos) {
        out += svg.substr(i);
        break;
      }
      const std::string_view id = svg.substr(i + 4, end - i - 4);
      // gnuplot itself repeats some ids (gnuplot_plot_N for a curve and for its key entry):
      // later repeats get a suffix; references keep pointing at the first.
      const int seen = emitted[std::string(id)]++;
      out += "id=";
      out += quote;
      out += prefix;
      out += id;
      if (seen > 0) out += "_" + std::to_string(seen + 1);
      out += quote;
      i = end;
      continue;
    }
    if (c == '#' && i > 0 && (svg[i - 1] == '\'' || svg[i - 1] == '"' || svg[i - 1] == '(')) {
      std::size_t end = i + 1;
      while (end < svg.size() && id_char(svg[end])) ++end;
      if (ids.contains(svg.substr(i + 1, end - i - 1))) {
        out += '#';
        out += prefix;
        continue;
      }
    }
    out += c;
  }
  const std::string gnuplot_title = "<title>Gnuplot</title>";
  if (const std::size_t t = out.find(gnuplot_title); t != std::string::npos) {
    out.replace(t, gnuplot_title.size(), "<title>" + html_escape(title) + "</title>");
  }
  while (!out.empty() && std::isspace(static_cast<unsigned char>(out.back()))) out.pop_back();
  return out;
}

}  // namespace gyrogate::calib
