#pragma once
// `omniloc report`, step 2: results.json. Every number the page shows is read from this object
// (report_page.hpp looks each one up by its JSON pointer), the thesis's values beside ours.

#include <filesystem>
#include <optional>

#include "omniloc/json_output.hpp"
#include "omniloc/report_data.hpp"

namespace omniloc::cli {

/// Sections, in order: table_2_1, findings, chapter_3, chapter_6, figure_6_1, chapter_5 (the
/// report's first sections, kept as they were), then chapter_2_figures, chapter_3_figures,
/// beyond_thesis, reproduction, units and provenance.
Json reportJson(const ReportData& data, const ReportOptions& options);

/// provenance.figures: whether the figures were drawn, and if not why (the page's notice).
void setFigureStatus(Json& results, bool drawn, const std::string& notice,
                     const std::string& python, const std::string& script, double seconds);

/// beyond_thesis.consistency_matrix: the matrix scripts/consistency_matrix.py made (`file`, the
/// script's matrix.json, docs/consistency-matrix.json), copied with the seeds' count, the band,
/// the scenario and every cell; or built = false, with how to build it, where there is no file
/// or it cannot be read (`warning` then says why). The report does not run the matrix itself.
void setConsistencyMatrix(Json& results, const std::optional<std::filesystem::path>& file,
                          std::string* warning = nullptr);

}  // namespace omniloc::cli
