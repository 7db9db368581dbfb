#pragma once
// `omniloc report`, step 2: results.json. Every number the page shows is read from this object
// (report_page.hpp looks each one up by its JSON pointer), the thesis's values beside ours.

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

}  // namespace omniloc::cli
