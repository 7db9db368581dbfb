#pragma once
// `omniloc report`, step 3: the figures, drawn by scripts/report_figures.py (Debian's
// python3-matplotlib) from the CSV under OUT/data and OUT/stereo, as OUT/figures/ID.png.

#include <filesystem>
#include <optional>
#include <string>

#include "omniloc/report_page.hpp"

namespace omniloc::cli {

struct FigureRun {
  bool drawn = false;
  std::string notice;  ///< why not, when not (shown on the page)
  std::string python;  ///< the interpreter used
  std::string script;
  double seconds = 0.0;
};

/// Finds a python3 that imports matplotlib and numpy ($OMNILOC_PYTHON alone when set, else the
/// one CMake found, python3 on PATH, /usr/bin/python3) and the script ($OMNILOC_REPORT_FIGURES,
/// beside the installed executable under share/omniloc, the source tree's scripts/), and runs it.
FigureRun drawFigures(const std::filesystem::path& out, int jobs);

/// OUT/figures/ID.png of every figure that exists, base64-encoded.
FigureImages loadFigures(const std::filesystem::path& out);

/// Where the page's links to docs/ point: the source tree when it is there, else nothing.
std::string docRoot();

/// The consistency matrix scripts/consistency_matrix.py made (docs/fusion.md, "The consistency
/// matrix"): $OMNILOC_CONSISTENCY_MATRIX when set (only it), else
/// share/omniloc/consistency-matrix.json beside an installed executable, else the source tree's
/// docs/consistency-matrix.json; nothing where none is.
std::optional<std::filesystem::path> findConsistencyMatrix();

}  // namespace omniloc::cli
