// gnuplot's SVG made fit to sit inline in an HTML page beside other figures. Pure; any thread.
#pragma once

#include <string>
#include <string_view>

namespace gyrogate::calib {

// The XML prolog dropped, the <title> set to `title` (escaped), every id (and every reference to
// it, '#id' after a quote or '(') prefixed with `prefix` so that ids stay unique in the page;
// an id gnuplot repeats gets a suffix _2, _3, ... on its repeats (references keep the first).
[[nodiscard]] std::string inline_svg(std::string_view svg, std::string_view prefix,
                                     std::string_view title);

}  // namespace gyrogate::calib
