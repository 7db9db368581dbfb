#pragma once
// `omniloc report`, step 4: index.html, from results.json and the figures' PNG files.
//
// Every number in a table, caption or summary is looked up in results.json by its JSON pointer
// and written as <span data-json="POINTER" data-scale="S" data-format="f2">TEXT</span>, TEXT
// being printf's "%.2f" of value x S (n/a for null). scripts/check_report.py reads the page and
// results.json and checks each one, so the page cannot show a number the JSON does not hold.

#include <map>
#include <string>

#include "omniloc/json_output.hpp"

namespace omniloc::cli {

/// A figure's PNG file, base64-encoded for a data: URI (empty: not drawn).
using FigureImages = std::map<std::string, std::string>;

/// `doc_root`: where the links to docs/ point (the source tree; empty: relative links).
std::string reportPage(const Json& results, const FigureImages& images,
                       const std::string& doc_root);

/// The figures' ids, in page order: the PNG of figure ID is figures/ID.png.
std::vector<std::string> reportFigureIds();

}  // namespace omniloc::cli
