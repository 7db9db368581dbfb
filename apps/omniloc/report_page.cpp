// `omniloc report`, step 4: index.html (report_page.hpp).

#include "omniloc/report_page.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <vector>

#include "omniloc/geometry/angle.hpp"
#include "omniloc/io/csv.hpp"

namespace omniloc::cli {

namespace {

constexpr double kMm = 1e3;
constexpr double kDeg = 180.0 / kPi;

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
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

/// The page under construction: results.json, the figures, the HTML so far.
class Page {
 public:
  Page(const Json& root, const FigureImages& images, std::string doc_root)
      : root_(root), images_(images), doc_root_(std::move(doc_root)) {}

  const Json& at(const std::string& pointer) const { return root_.at(Json::json_pointer(pointer)); }

  /// A number of results.json: value x scale in printf's format ("f1", "e3"), tagged with its
  /// pointer for the page check.
  std::string num(const std::string& pointer, double scale = 1.0,
                  const std::string& format = "f3") const {
    const Json& v = at(pointer);
    std::string text = "n/a";
    if (v.is_number()) {
      char buf[64];
      const int digits = std::stoi(format.substr(1));
      std::snprintf(buf, sizeof buf, format[0] == 'e' ? "%.*e" : "%.*f", digits,
                    v.get<double>() * scale);
      text = buf;
    }
    return "<span data-json=\"" + escape(pointer) + "\" data-scale=\"" + io::formatNumber(scale) +
           "\" data-format=\"" + format + "\">" + text + "</span>";
  }

  /// A number with the format its size needs: fixed with 3 decimals from 0.01 to 1e4,
  /// scientific with 3 otherwise.
  std::string auto_num(const std::string& pointer, double scale = 1.0) const {
    const Json& v = at(pointer);
    const double a = v.is_number() ? std::abs(v.get<double>() * scale) : 1.0;
    return num(pointer, scale, (a == 0.0 || (a >= 0.01 && a < 1e4)) ? "f3" : "e3");
  }

  std::string text(const std::string& pointer) const {
    const Json& v = at(pointer);
    return escape(v.is_string() ? v.get<std::string>() : v.dump());
  }

  std::string docLink(const std::string& doc) const {
    const std::string href = doc_root_.empty() ? doc : doc_root_ + "/" + doc;
    return "<a href=\"" + escape(href) + "\">" + escape(doc) + "</a>";
  }

  /// A flag beside a number that shows an inconsistent filter (or a value out of its band).
  static std::string flag(bool raise, const std::string& why) {
    return raise ? " <span class=\"flag\" title=\"" + escape(why) + "\">&#9888; " + why + "</span>"
                 : "";
  }

  void heading(int level, const std::string& id, const std::string& title) {
    html_ << "<h" << level << " id=\"" << id << "\">" << title << "</h" << level << ">\n";
  }
  void paragraph(const std::string& body) { html_ << "<p>" << body << "</p>\n"; }
  void raw(const std::string& body) { html_ << body; }

  /// A table with its caption above, as the thesis numbers it.
  void table(const std::string& id, const std::string& caption,
             const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows) {
    html_ << "<table id=\"" << id << "\"><caption>" << caption << "</caption><thead><tr>";
    for (const std::string& h : header) {
      html_ << "<th>" << h << "</th>";
    }
    html_ << "</tr></thead><tbody>\n";
    for (const std::vector<std::string>& row : rows) {
      html_ << "<tr>";
      for (const std::string& cell : row) {
        // A cell that opens with a number is set right-aligned, as numbers are read.
        html_ << (cell.rfind("<span data-json", 0) == 0 ? "<td class=\"n\">" : "<td>") << cell
              << "</td>";
      }
      html_ << "</tr>\n";
    }
    html_ << "</tbody></table>\n";
  }

  /// A figure drawn by scripts/report_figures.py, embedded; or its caption and why it is not.
  void figure(const std::string& id, const std::string& caption) {
    html_ << "<figure id=\"fig-" << id << "\">";
    const auto image = images_.find(id);
    if (image != images_.end() && !image->second.empty()) {
      html_ << "<img alt=\"" << escape(id) << "\" src=\"data:image/png;base64," << image->second
            << "\">";
    } else {
      html_ << "<p class=\"missing\">Figure not drawn: "
            << escape(at("/provenance/figures/notice").get<std::string>()) << "</p>";
    }
    html_ << "<figcaption>" << caption << "</figcaption></figure>\n";
  }

  /// A caption for what is not built yet, and a line saying so.
  void notBuilt(const std::string& id, const std::string& caption, const std::string& line) {
    html_ << "<figure id=\"fig-" << id << "\" class=\"not-built\"><p class=\"missing\">" << line
          << "</p><figcaption>" << caption << "</figcaption></figure>\n";
  }

  std::string str() const { return html_.str(); }

 private:
  const Json& root_;
  const FigureImages& images_;
  std::string doc_root_;
  std::ostringstream html_;
};

std::string ptr(const std::string& base, std::size_t index, const std::string& key) {
  return base + "/" + std::to_string(index) + "/" + key;
}

// ---------------------------------------------------------------------------------------------

void header(Page& p) {
  p.raw(
      "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>omniloc report: "
      "the thesis's experiments in simulation</title><style>"
      "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}"
      "table{border-collapse:collapse;margin:1em 0;font-size:0.9em}"
      "caption{caption-side:top;text-align:left;font-weight:bold;padding:0.3em 0}"
      "td,th{border:1px solid #ccc;padding:0.2em 0.5em;text-align:left;vertical-align:top}"
      "td.n{text-align:right;white-space:nowrap}th{background:#f0f0f0}"
      "figure{margin:1.5em 0}figure img{max-width:100%;border:1px solid #ddd}"
      "figcaption{font-weight:bold;margin-top:0.3em}.flag{color:#b00;font-weight:bold}"
      ".missing{background:#fff3cd;padding:0.5em;border:1px solid #e0c060}"
      ".notice{background:#fde2e2;padding:0.7em;border:1px solid #d88}"
      ".reproduced{color:#070;font-weight:bold}.differs{color:#b00;font-weight:bold}"
      "</style></head><body>\n");
  p.heading(1, "top", "omniloc: the thesis's experiments in simulation");
  p.paragraph("omniloc " + p.text("/provenance/omniloc_version") + " (commit " +
              p.text("/provenance/commit") + "), made by <code>" +
              p.text("/provenance/command_line") +
              "</code>: " + p.num("/provenance/runs", 1, "f0") + " runs per case, on " +
              p.num("/provenance/jobs", 1, "f0") + " threads; the experiments took " +
              p.num("/provenance/experiments_seconds", 1, "f1") +
              " s. Every number here is in results.json beside this page (units in its "
              "<code>units</code>, seeds in <code>provenance.seeds</code>). Errors are true "
              "minus estimate; mean |error| where a table says so.");
  if (!p.at("/provenance/figures/drawn").get<bool>()) {
    p.raw("<p class=\"notice\" id=\"figures-notice\">Figures not drawn: " +
          p.text("/provenance/figures/notice") +
          ". The tables below are complete; each figure keeps its caption.</p>\n");
  }
  p.paragraph(
      "Contents: <a href=\"#reproduction\">Reproduction summary</a> | <a "
      "href=\"#chapter-2\">Chapter 2</a> | <a href=\"#chapter-3\">Chapter 3</a> | <a "
      "href=\"#chapter-5\">Chapter 5</a> | <a href=\"#chapter-6\">Chapter 6</a> | <a "
      "href=\"#beyond\">Beyond the thesis</a>");
}

void reproduction(Page& p) {
  p.heading(2, "reproduction", "Reproduction summary");
  p.paragraph(
      "Each finding of the thesis with its number, ours, and a verdict. The criterion is in "
      "the finding; \"differs\" gives the reason in one line and the section of docs/ that "
      "explains it.");
  std::vector<std::vector<std::string>> rows;
  const Json& list = p.at("/reproduction");
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::string base = "/reproduction/" + std::to_string(k);
    const std::string verdict = list[k]["verdict"].get<std::string>();
    // Lengths and angles as the thesis writes them: mm and degrees.
    const std::string unit = list[k]["unit"].get<std::string>();
    const auto shown = [&](const std::string& key) {
      return unit == "m"     ? p.num(base + "/" + key, kMm, "f0")
             : unit == "rad" ? p.num(base + "/" + key, kDeg, "f1")
                             : p.auto_num(base + "/" + key);
    };
    rows.push_back(
        {p.text(base + "/where"), p.text(base + "/finding"), shown("thesis"), shown("ours"),
         unit == "m"     ? std::string("mm")
         : unit == "rad" ? std::string("deg")
                         : escape(unit),
         "<span class=\"" + std::string(verdict == "reproduced" ? "reproduced" : "differs") +
             "\">" + escape(verdict) + "</span>",
         p.text(base + "/reason") + " (" + p.docLink(list[k]["doc"].get<std::string>()) + ")"});
  }
  p.table("table-reproduction", "Reproduction: the thesis's findings against ours",
          {"where", "finding", "thesis", "ours", "unit", "verdict", "why"}, rows);
}

// ---------------------------------------------------------------------------------------------
// Chapter 2

void chapter2(Page& p) {
  p.heading(2, "chapter-2", "Chapter 2: kinematics, least squares against averaging");
  std::vector<std::vector<std::string>> rows;
  const Json& t = p.at("/table_2_1");
  for (std::size_t k = 0; k < t.size(); ++k) {
    const auto pair = [&](const std::string& ours, const std::string& theirs, double scale,
                          const std::string& format) {
      const bool opposite =
          std::signbit(t[k][ours].get<double>()) != std::signbit(t[k][theirs].get<double>());
      return p.num(ptr("/table_2_1", k, ours), scale, format) + " (" +
             p.num(ptr("/table_2_1", k, theirs), scale, format) + ")" +
             Page::flag(
                 opposite && t[k]["case"].get<std::string>().find("IWC") != std::string::npos,
                 "sign differs");
    };
    rows.push_back(
        {p.text(ptr("/table_2_1", k, "case")), p.text(ptr("/table_2_1", k, "direction")),
         p.text(ptr("/table_2_1", k, "method")), p.num(ptr("/table_2_1", k, "runs"), 1, "f0"),
         pair("e_long", "thesis_e_long", kMm, "f0"), pair("e_lat", "thesis_e_lat", kMm, "f0"),
         pair("e_psi", "thesis_e_psi", kDeg, "f1")});
  }
  p.table("table-2-1",
          "Table 2.1: mean end-pose error of odometry on circles, IWC and AWC, both solutions: "
          "ours (thesis)",
          {"case", "direction", "method", "runs", "e_long [mm]", "e_lat [mm]", "e_psi [deg]"},
          rows);
  p.paragraph(
      "Platform frame, true minus estimate, the mean over the runs. The simulator stands in for "
      "the thesis's platform (docs/simulator.md); where IWC's signs differ the reproduction "
      "summary says why.");
  p.figure("fig2_3",
           "Fig. 2.3: estimated trajectories of the first run (seed 1) of each case, averaging "
           "(the thesis's dd) and least squares against the truth; equal axes. Thesis, one IWC "
           "run: averaging ex " +
               p.num("/chapter_2_figures/figure_2_3/thesis/averaging/ex", 1, "f3") + " m, ey " +
               p.num("/chapter_2_figures/figure_2_3/thesis/averaging/ey", 1, "f3") +
               " m; least squares ex " +
               p.num("/chapter_2_figures/figure_2_3/thesis/lsq/ex", 1, "f3") + " m, ey " +
               p.num("/chapter_2_figures/figure_2_3/thesis/lsq/ey", 1, "f3") + " m");
  std::vector<std::vector<std::string>> ends;
  const std::string base = "/chapter_2_figures/figure_2_3/first_runs";
  for (std::size_t k = 0; k < p.at(base).size(); ++k) {
    ends.push_back({p.text(ptr(base, k, "case")), p.text(ptr(base, k, "method")),
                    p.num(ptr(base, k, "ex"), 1, "f3"), p.num(ptr(base, k, "ey"), 1, "f3"),
                    p.num(ptr(base, k, "epsi"), kDeg, "f1")});
  }
  p.table("table-2-3-ends",
          "Fig. 2.3, end errors of the plotted runs (world frame, true - estimate)",
          {"case", "method", "ex [m]", "ey [m]", "e_psi [deg]"}, ends);
  const std::string f24 = "/chapter_2_figures/figure_2_4/";
  p.figure("fig2_4",
           "Fig. 2.4: heading of the odometry (averaging, least squares) against the integrated "
           "gyro and the truth, IWC R = 1.75 m ccw with a gyro (seed 1, its own run: the gyro "
           "adds a 20 s standstill). End heading error: averaging " +
               p.num(f24 + "end_heading_error_averaging", kDeg, "f1") + " deg (thesis " +
               p.num(f24 + "thesis/end_heading_error_averaging", kDeg, "f1") + "), least squares " +
               p.num(f24 + "end_heading_error_lsq", kDeg, "f1") + " deg (thesis " +
               p.num(f24 + "thesis/end_heading_error_lsq", kDeg, "f1") + "), gyro " +
               p.num(f24 + "end_heading_error_gyro", kDeg, "f1") + " deg");
}

// ---------------------------------------------------------------------------------------------
// Chapter 3

void table31(Page& p) {
  std::vector<std::vector<std::string>> rows;
  const std::string base = "/chapter_3/odometry_series";
  const Json& series = p.at(base);
  const char* axes[3] = {"e_long", "e_lat", "e_psi"};
  for (std::size_t k = 0; k < series.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      const std::string s = base + "/" + std::to_string(k);
      const std::string axis = axes[a];
      const bool has_thesis = !series[k]["thesis"].is_null();
      const std::string t = s + "/thesis/" + std::to_string(a);
      const auto thesis = [&](const std::string& key) {
        return has_thesis ? p.auto_num(t + "/" + key) : std::string("-");
      };
      rows.push_back(
          {a == 0 ? p.text(s + "/series") : "", axis, a == 0 ? p.num(s + "/runs", 1, "f0") : "",
           p.auto_num(s + "/" + axis + "/mean"), thesis("mean"), p.auto_num(s + "/" + axis + "/m2"),
           thesis("m2"), p.auto_num(s + "/Vo_axis/" + std::to_string(a)), thesis("Vo"),
           p.auto_num(s + "/model_independent/" + std::to_string(a)), thesis("model")});
    }
  }
  p.table("table-3-1",
          "Table 3.1 (and the circle series of Table 3.2): end-error moments and Vo per series "
          "(random errors, AWC; "
          "simulated Vo 1.4e-4 m^2/m); Table 3.1's thesis values beside its four straights",
          {"series", "axis", "runs", "mean", "thesis", "m2", "thesis", "Vo [m^2/m]", "thesis",
           "model variance", "thesis"},
          rows);
  p.paragraph("m [m] or rad, m2 [m^2] or rad^2. Pooled: Vo from the lateral errors " +
              p.auto_num("/chapter_3/Vo") + " m^2/m (thesis " +
              p.auto_num("/chapter_3/thesis/Vo_low") + " .. " +
              p.auto_num("/chapter_3/thesis/Vo_high") + ", used " +
              p.auto_num("/chapter_3/thesis/Vo") + "); longitudinal " +
              p.auto_num("/chapter_3/Vo_long") + ", heading " + p.auto_num("/chapter_3/Vo_psi") +
              "; the correlated fit Vo " + p.auto_num("/chapter_3/Vo_correlated") + ", rho " +
              p.auto_num("/chapter_3/wheel_correlation") + " (docs/calibration.md).");
}

void table32(Page& p) {
  std::vector<std::vector<std::string>> rows;
  const std::string base = "/chapter_3/circle";
  for (std::size_t k = 0; k < p.at(base).size(); ++k) {
    for (const bool thesis : {false, true}) {
      const std::string s = base + "/" + std::to_string(k) + (thesis ? "/thesis" : "");
      rows.push_back({thesis ? "" : p.text(base + "/" + std::to_string(k) + "/axis"),
                      thesis ? "thesis" : "ours", p.auto_num(s + "/mean_ccw"),
                      p.auto_num(s + "/variance_ccw"), p.auto_num(s + "/mean_cw"),
                      p.auto_num(s + "/variance_cw"), p.auto_num(s + "/mean_all"),
                      p.auto_num(s + "/m2_all"), p.auto_num(s + "/model"),
                      p.num(s + "/model_over_m2", 1, "f2")});
    }
  }
  p.table("table-3-2",
          "Table 3.2: circle R = 1 m at 0.3 m/s, AWC, ccw and cw: moments and the diagonal "
          "model's variance (Vo = 1.4e-4)",
          {"axis", "", "mean ccw", "s^2 ccw", "mean cw", "s^2 cw", "mean all", "m2 all", "model",
           "model / m2"},
          rows);
}

void tables33and34(Page& p) {
  std::vector<std::vector<std::string>> kg;
  std::vector<std::vector<std::string>> noise;
  const std::string base = "/chapter_3/gyro_series";
  for (std::size_t k = 0; k < p.at(base).size(); ++k) {
    const std::string s = base + "/" + std::to_string(k);
    kg.push_back({p.text(s + "/series"), p.num(s + "/runs", 1, "f0"), p.num(s + "/scale", 1, "f4"),
                  p.num(s + "/scale_std", 1, "f4"), p.num(s + "/thesis_scale", 1, "f4")});
    noise.push_back({p.text(s + "/series"), p.num(s + "/runs", 1, "f0"),
                     p.num(s + "/mean_heading_error", 1, "f4"),
                     p.num(s + "/thesis_noise/mean_heading_error", 1, "f4"),
                     p.num(s + "/heading_error_variance", 1, "f4"),
                     p.num(s + "/thesis_noise/heading_error_variance", 1, "f4"),
                     p.num(s + "/heading_error_std", 1, "f4"),
                     p.num(s + "/thesis_noise/heading_error_std", 1, "f4"),
                     p.num(s + "/rate_variance", 1, "e3"),
                     p.num(s + "/thesis_noise/rate_variance", 1, "e3")});
  }
  p.table("table-3-3",
          "Table 3.3: gyro scale Kg per yaw rate and direction (default errors): ours, thesis",
          {"series", "runs", "Kg", "std", "thesis Kg"}, kg);
  p.paragraph("Kg over all circles " + p.num("/chapter_3/gyro_scale", 1, "f4") + " (thesis used " +
              p.num("/chapter_3/thesis/gyro_scale", 1, "f4") + "), correction factor " +
              p.num("/chapter_3/gyro_correction_factor", 1, "f4") + ".");
  p.table("table-3-4",
          "Table 3.4: end-heading error of the gyro alone and Vbar_g; the thesis's values are "
          "per yaw rate (both directions)",
          {"series", "runs", "mean e_psi [rad]", "thesis", "s^2 [rad^2]", "thesis", "s [rad]",
           "thesis", "Vbar_g [rad^2/rad]", "thesis"},
          noise);
  p.paragraph("Vbar_g over the series " + p.num("/chapter_3/gyro_rate_variance", 1, "e3") +
              " rad^2/rad (thesis used " + p.num("/chapter_3/thesis/gyro_rate_variance", 1, "e3") +
              ").");
}

void chapter3(Page& p) {
  p.heading(2, "chapter-3", "Chapter 3: sensor error models, calibrated from simulated runs");
  p.paragraph(
      "The calibration tools (docs/calibration.md) on series the simulator made with the "
      "reference platform's errors.");
  table31(p);
  table32(p);
  tables33and34(p);
  const std::string f31 = "/chapter_3_figures/figure_3_1/";
  p.figure("fig3_1", "Fig. 3.1: distribution of the drift-compensated gyro readings at rest (" +
                         p.num(f31 + "duration", 1, "f0") +
                         " s, (3.17)) with the fitted Gaussian; variance " +
                         p.num(f31 + "sigma2", 1, "e3") + " (rad/s)^2 (thesis " +
                         p.num(f31 + "thesis_sigma2", 1, "e3") + "), excess kurtosis " +
                         p.num(f31 + "excess_kurtosis", 1, "f3"));
  const std::string f32 = "/chapter_3_figures/figure_3_2/";
  p.figure("fig3_2",
           "Fig. 3.2: isolines of the tracker's readings over the surveyed grid (" +
               p.num(f32 + "grid_points", 1, "f0") +
               " points, the lab of seed 1): lines of constant true x and y through the mean "
               "readings, the distortion magnified; largest distortion " +
               p.num(f32 + "max_distortion", kMm, "f1") + " mm");
  const std::string f33 = "/chapter_3_figures/figure_3_3/";
  p.figure("fig3_3",
           "Fig. 3.3: tracker fixes before and after the calibration table on a circle (Table "
           "6.2a's run, seed 1), against the truth; RMS error " +
               p.num(f33 + "rms_raw", kMm, "f1") + " mm raw, " +
               p.num(f33 + "rms_corrected", kMm, "f1") + " mm corrected");
}

// ---------------------------------------------------------------------------------------------
// Chapter 5

void chapter5(Page& p) {
  p.heading(2, "chapter-5", "Chapter 5: the stereo camera");
  p.paragraph(
      "The simulated stereo head (docs/stereo-camera.md); details in "
      "docs/stereo-experiments.md.");
  const std::string base = "/chapter_5/figure_5_10";
  p.figure(
      "stereo_fig5_10",
      "Fig. 5.10: 2-sigma ellipses of (5.4) at V = " + p.num(base + "/pixel_variance", 1, "f0") +
          " px^2 against the triangulated noisy pixel pairs (seed " +
          p.num(base + "/seed", 1, "f0") + "); the thesis plane, camera at the origin");
  std::vector<std::vector<std::string>> rows;
  const Json& cases = p.at(base + "/cases");
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string c = base + "/cases/" + std::to_string(k);
    rows.push_back(
        {p.num(c + "/range", 1, "f0"), p.num(c + "/bearing", kDeg, "f0"),
         p.num(c + "/sigma_along_ray", kMm, "f1"), p.num(c + "/sigma_across_ray", kMm, "f1"),
         p.num(c + "/coverage", 1, "f4") +
             Page::flag(!cases[k]["coverage_in_band"].get<bool>(), "outside its band"),
         p.num(c + "/coverage_band/0", 1, "f4") + " .. " + p.num(c + "/coverage_band/1", 1, "f4"),
         p.num(c + "/mean_offset_along_ray", kMm, "f1"),
         p.num(c + "/predicted_bias_along_ray", kMm, "f1"),
         p.num(c + "/median_offset_along_ray", kMm, "f1")});
  }
  p.table("table-5-10",
          "Fig. 5.10, numbers: share of the draws inside the 2-sigma ellipse (expected " +
              p.num(base + "/expected_coverage", 1, "f4") +
              ", 99.9 % band) and the bias along "
              "the ray (no thesis values)",
          {"range [m]", "bearing [deg]", "sigma ray [mm]", "sigma lateral [mm]", "coverage", "band",
           "mean ray [mm]", "predicted [mm]", "median [mm]"},
          rows);
}

// ---------------------------------------------------------------------------------------------
// Chapter 6

void fusionTable(Page& p, const std::string& table, const std::string& id) {
  std::vector<std::vector<std::string>> rows;
  const Json& all = p.at("/chapter_6");
  std::string label;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (all[k]["table"] != table) {
      continue;
    }
    label = all[k]["case"].get<std::string>();
    const std::string r = "/chapter_6/" + std::to_string(k);
    rows.push_back(
        {p.text(r + "/sensors"), p.num(r + "/runs", 1, "f0"),
         p.num(r + "/mean_abs_e_long", kMm, "f1"), p.num(r + "/mean_abs_e_lat", kMm, "f1"),
         p.num(r + "/mean_abs_e_psi", kDeg, "f2"), p.num(r + "/mean_rmse_position", kMm, "f1"),
         p.num(r + "/mean_nees_final", 1, "f2") +
             Page::flag(!all[k]["nees_final_in_band"].get<bool>(), "inconsistent") + " [" +
             p.num(r + "/nees_final_band/0", 1, "f2") + ", " +
             p.num(r + "/nees_final_band/1", 1, "f2") + "]",
         p.num(r + "/mean_nees", 1, "f2") +
             Page::flag(!all[k]["nees_in_band"].get<bool>(), "inconsistent") + " [" +
             p.num(r + "/nees_band/0", 1, "f0") + ", " + p.num(r + "/nees_band/1", 1, "f0") + "]",
         "not in the text"});
  }
  p.table(id,
          "Table " + table + ": " + escape(label) +
              ": mean |end error| (platform frame), position RMSE and NEES; the thesis's values "
              "are not in the available text",
          {"sensors", "runs", "e_long [mm]", "e_lat [mm]", "e_psi [deg]", "RMSE pos [mm]",
           "NEES final [95 % band]", "NEES over time [band]", "thesis"},
          rows);
}

void stereoDemoTable(Page& p) {
  std::vector<std::vector<std::string>> rows;
  const std::string base = "/chapter_5/stereo_demo";
  const Json& all = p.at(base + "/rows");
  for (std::size_t k = 0; k < all.size(); ++k) {
    const std::string r = base + "/rows/" + std::to_string(k);
    const int out = all[k]["nees_out_of_band"].get<int>();
    rows.push_back(
        {p.text(r + "/sensors"), p.num(r + "/runs", 1, "f0"),
         p.num(r + "/mean_end_position", kMm, "f1"), p.num(r + "/median_end_position", kMm, "f1"),
         p.num(r + "/mean_abs_e_long", kMm, "f1"), p.num(r + "/mean_abs_e_lat", kMm, "f1"),
         p.num(r + "/mean_abs_e_psi", kDeg, "f2"), p.num(r + "/median_ratio_to_odometry", 1, "f3"),
         p.num(r + "/mean_nees", 1, "f2"),
         p.num(r + "/nees_out_of_band", 1, "f0") + Page::flag(out > 0, "seeds outside the band")});
  }
  p.table("table-stereo-demo",
          "Figs. 6.3-6.5 over seeds: the stereo demo's end-pose error and mean NEES over time "
          "(seeds out of [" +
              p.num(base + "/nees_band/0", 1, "f0") + ", " + p.num(base + "/nees_band/1", 1, "f0") +
              "] flagged; no thesis values)",
          {"sensors", "seeds", "end mean [mm]", "median [mm]", "e_long [mm]", "e_lat [mm]",
           "e_psi [deg]", "ratio to odometry", "NEES", "seeds out of band"},
          rows);
}

void table63(Page& p) {
  const std::string t = "/chapter_5/table_6_3/";
  std::vector<std::vector<std::string>> rows;
  const auto stage = [&](const std::string& name, const std::string& key) {
    rows.push_back({name, p.num(t + key, kMm, "f3")});
  };
  stage("image processing (landmark extraction, every frame)", "image_processing");
  stage("triangulation (5.3)-(5.4), into the platform frame", "triangulation");
  stage("odometry and gyro filter (EKF1 + EKF2, augmented predict)", "odometry_gyro");
  stage("augmented filter updates (association, flush, updates)", "augmented_updates");
  stage("whole", "whole");
  stage("sum of the stages", "stages_sum");
  stage("for reference: EKF1 + EKF2 alone, no camera", "odometry_gyro_without_camera");
  p.table("table-6-3",
          "Table 6.3: CPU time of the localisation algorithm for a " +
              p.num(t + "duration", 1, "f0") + " s experiment (stereo demo seed " +
              p.num(t + "seed", 1, "f0") + ", " + p.num(t + "frames", 1, "f0") +
              " frames; wall time of one thread; no thesis values)",
          {"stage", "time [ms]"}, rows);
}

void chapter6(Page& p) {
  p.heading(2, "chapter-6", "Chapter 6: experimental results");
  p.paragraph(
      "The two-stage filter of Chapter 4 on the simulated platform with the default "
      "(thesis-measured) errors; tracker fixes 180 ms late, compensated. The extracted thesis "
      "text stops inside Sec. 5.8: Chapter 6's tables and figures survive as titles only, so "
      "ours stand alone. NEES (3 dof) is flagged where it leaves its band: the final NEES's "
      "95 % chi-square band for the mean of the runs, and [1, 6] for the mean over time "
      "(docs/fusion.md).");
  fusionTable(p, "6.1", "table-6-1");
  fusionTable(p, "6.2a", "table-6-2a");
  fusionTable(p, "6.2b", "table-6-2b");
  std::vector<std::vector<std::string>> rows;
  for (std::size_t k = 0; k < p.at("/figure_6_1").size(); ++k) {
    rows.push_back({p.num(ptr("/figure_6_1", k, "tracker_rate"), 1, "f1"),
                    p.num(ptr("/figure_6_1", k, "mean_rmse_position"), kMm, "f2"),
                    p.num(ptr("/figure_6_1", k, "mean_end_position"), kMm, "f2")});
  }
  p.figure("fig6_1",
           "Fig. 6.1: influence of the tracker's update rate on the position error (circle R = "
           "1.75 m, IWC, odometry + gyro + tracker; mean over the runs)");
  p.table("table-6-1-points", "Fig. 6.1, numbers",
          {"tracker rate [Hz]", "position RMSE [mm]", "end position error [mm]"}, rows);
  const std::string f62 = "/chapter_5/figure_6_2/";
  p.figure("stereo_fig6_2",
           "Fig. 6.2: effect of a wrong filter initialisation (0.5 m and 10 deg off, stated to "
           "1 cm; stereo demo seed " +
               p.num(f62 + "seed", 1, "f0") + "): initialised from the landmarks, end error " +
               p.num(f62 + "corrected_end_position", kMm, "f1") + " mm; the wrong pose kept, " +
               p.num(f62 + "uncorrected_end_position", kMm, "f1") + " mm");
  p.figure("stereo_fig6_3",
           "Fig. 6.3: the commanded motion of the stereo demo (seed " +
               p.num("/chapter_5/figures_6_3_6_5/seed", 1, "f0") +
               "): odometry alone, with the gyro, and with stereo (augmented and map filters) "
               "against the truth; equal axes");
  p.figure("stereo_fig6_4_6_5",
           "Figs. 6.4 and 6.5: position and heading error, odometry alone against stereo "
           "(augmented filter), with the filter's 2 sigma");
  stereoDemoTable(p);
  table63(p);
}

// ---------------------------------------------------------------------------------------------
// Beyond the thesis

void overTime(Page& p) {
  const std::string base = "/beyond_thesis/over_time/";
  p.figure("error_time",
           "Position and heading error against time with the filter's +-2 sigma, for each "
           "sensor set (beyond the thesis; Table 6.2a's case, seed " +
               p.num(base + "seed", 1, "f0") + ")");
  p.figure("nees_time", "NEES against time with its 95 % chi-square band [" +
                            p.num(base + "nees_band/0", 1, "f3") + ", " +
                            p.num(base + "nees_band/1", 1, "f3") +
                            "] (3 dof; beyond the thesis; the same run)");
  std::vector<std::vector<std::string>> rows;
  const Json& tracks = p.at(base + "tracks");
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    const std::string r = base + "tracks/" + std::to_string(k);
    const double share = tracks[k]["nees_share_in_band"].get<double>();
    const double mean = tracks[k]["nees_mean"].get<double>();
    rows.push_back({p.text(r + "/sensors"), p.num(r + "/rmse_position", kMm, "f1"),
                    p.num(r + "/end_position", kMm, "f1"),
                    p.num(r + "/nees_mean", 1, "f2") +
                        Page::flag(!(mean >= 1.0 && mean <= 6.0), "inconsistent"),
                    p.num(r + "/nees_share_in_band", 100.0, "f1") +
                        Page::flag(share < 0.8, "NEES outside its band too often")});
  }
  p.table("table-over-time",
          "Error and NEES over time (beyond the thesis): the run of the figures above and below",
          {"sensors", "position RMSE [mm]", "end position [mm]", "mean NEES",
           "time in the 95 % band [%]"},
          rows);
  p.figure("ellipses",
           "Covariance ellipses (2 sigma, every 5 s) along the trajectory, odometry alone and "
           "odometry + gyro (beyond the thesis; the same run)");
  p.figure("delay",
           "Tracker delay compensated or not: position error against time, odometry + gyro + "
           "tracker (beyond the thesis; the same run, fixes 180 ms late)");
}

/// A key of results.json as a JSON pointer's token ("odometry/with" -> "odometry~1with").
std::string pointerToken(const std::string& key) {
  std::string out;
  for (const char c : key) {
    out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  }
  return out;
}

/// The consistency matrix of docs/fusion.md: scripts/consistency_matrix.py's file, as
/// results.json copied it (beyond_thesis.consistency_matrix); the report does not make it.
void consistencyMatrix(Page& p) {
  const std::string base = "/beyond_thesis/consistency_matrix";
  const std::string fusion = "docs/fusion.md#a-truth-the-filter-does-not-share";
  const std::string simulator =
      "docs/simulator.md#a-truth-the-filter-does-not-share---noise-realistic";
  if (!p.at(base + "/built").get<bool>()) {
    p.notBuilt("consistency_matrix", "Consistency matrix (beyond the thesis)",
               "Not built: " + p.text(base + "/notice") + ". Build it with <code>" +
                   p.text(base + "/how/command") + "</code>, then " + p.text(base + "/how/then") +
                   "; see " + p.docLink(fusion) + ".");
    return;
  }
  const Json& m = p.at(base);
  std::vector<std::string> header = {"truth differs by"};
  const Json& columns = m["columns"];
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::string col = base + "/columns/" + std::to_string(c);
    header.push_back(p.text(col + "/sensors") + ", " + p.text(col + "/filter") + " terms");
  }
  std::vector<std::vector<std::string>> rows;
  const Json& all = m["rows"];
  for (std::size_t k = 0; k < all.size(); ++k) {
    const std::string r = base + "/rows/" + std::to_string(k);
    std::vector<std::string> row = {p.text(r + "/truth") + "<br><small><code>" +
                                    p.text(r + "/simulate") + "</code></small>"};
    for (const Json& column : columns) {
      const std::string key = column["key"].get<std::string>();
      if (!all[k]["cells"].contains(key)) {
        row.push_back("-");
        continue;
      }
      const std::string c = r + "/cells/" + pointerToken(key);
      row.push_back(p.num(c + "/nees_final", 1, "f2") +
                    Page::flag(!all[k]["cells"][key]["final_in_band"].get<bool>(), "inconsistent") +
                    " / " + p.num(c + "/nees_over_time", 1, "f2"));
    }
    rows.push_back(row);
  }
  p.table("table-consistency-matrix",
          "Consistency matrix (beyond the thesis): mean final NEES / mean NEES over time over " +
              p.num(base + "/seeds", 1, "f0") + " seeds (" + p.num(base + "/first_seed", 1, "f0") +
              " to " + p.num(base + "/last_seed", 1, "f0") + "), <code>" +
              p.text(base + "/scenario") +
              "</code>; 3 is ideal; a final NEES outside its 95 % band [" +
              p.num(base + "/final_nees_band_95/0", 1, "f2") + ", " +
              p.num(base + "/final_nees_band_95/1", 1, "f2") + "] is flagged",
          header, rows);
  p.paragraph(
      "Rows: how the simulated truth differs from the filter's model, by each term of the "
      "realistic truth alone (<code>--noise default --set ...</code>, the options under its "
      "name), by all of them together (<code>--noise realistic</code>), or not at all (the "
      "filter's own model). Columns: the sensors fused (odometry alone; +gyro, odometry and "
      "gyro; +tracker, all three), each by the filter with its terms for such a truth "
      "(\"with\": its defaults, i.e. the gyro drift's random walk, the delay state, the table's "
      "floor and noise correlation, and the wheel correlation calibrated from runs of the same "
      "truth) and without them (<code>" +
      p.text(base + "/without_terms_config") +
      "</code>, the filter before these terms). A cell is the mean over the seeds of <code>omniloc "
      "evaluate</code>'s final NEES, then of its mean NEES over time (3 dof): 3 is ideal, above "
      "it the filter is over-confident, below it conservative; each cell's position RMSE is in "
      "results.json. Made by <code>" +
      p.text(base + "/made_by") + "</code>, not by this report run: the page shows <code>" +
      p.text(base + "/file") + "</code>. See " + p.docLink(fusion) + " and " +
      p.docLink(simulator) + ".");
}

/// The real-data accuracy (docs/accuracy.md): scripts/accuracy.sh's runs on the recorded data
/// sets beside the checkout, imported, estimated and scored by the report itself
/// (beyond_thesis.real_data_accuracy); not with --quick, nor where the data sets are not there.
void recordedData(Page& p) {
  const std::string base = "/beyond_thesis/real_data_accuracy";
  const std::string caption = "Real-data accuracy (beyond the thesis)";
  if (!p.at(base + "/built").get<bool>()) {
    p.notBuilt("recorded_data", caption,
               "Not built: " + p.text(base + "/notice") +
                   ". <code>bash scripts/accuracy.sh</code> builds the same table, with its "
                   "figures; see " +
                   p.docLink("docs/accuracy.md") + ".");
    return;
  }
  std::vector<std::vector<std::string>> rows;
  const Json& runs = p.at(base + "/runs");
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const std::string r = base + "/runs/" + std::to_string(k);
    std::string sensors;
    for (const Json& s : runs[k]["sensors"]) {
      sensors += (sensors.empty() ? "" : ", ") + escape(s.get<std::string>());
    }
    rows.push_back({p.text(r + "/label"), p.text(r + "/dataset"), sensors,
                    p.num(r + "/rows_scored", 1, "f0") + " of " + p.num(r + "/rows", 1, "f0"),
                    p.num(r + "/rmse_position", 1, "f4"), p.num(r + "/rmse_heading", 1, "f4"),
                    p.num(r + "/e_long", 1, "f3"), p.num(r + "/e_lat", 1, "f3"),
                    p.num(r + "/e_psi", 1, "f4"),
                    p.num(r + "/nees_mean", 1, "f2") +
                        Page::flag(!runs[k]["nees_mean_in_band"].get<bool>(), "inconsistent"),
                    p.num(r + "/nees_final", 1, "f2") +
                        Page::flag(!runs[k]["nees_final_in_band"].get<bool>(), "inconsistent")});
  }
  p.table("table-real-data-accuracy",
          caption +
              ": each recorded run estimated with no config and scored against its "
              "motion capture; mean NEES over time outside [" +
              p.num(base + "/nees_mean_band/0", 1, "f0") + ", " +
              p.num(base + "/nees_mean_band/1", 1, "f0") +
              "] and final NEES outside its 95 % chi-square band [" +
              p.num(base + "/nees_final_band/0", 1, "f3") + ", " +
              p.num(base + "/nees_final_band/1", 1, "f3") + "] flagged (3 dof)",
          {"run", "data set", "sensors", "rows scored", "position RMSE [m]", "heading RMSE [rad]",
           "e_long [m]", "e_lat [m]", "e_psi [rad]", "mean NEES", "final NEES"},
          rows);
  p.paragraph(
      "Recorded data, not simulation: UTIAS MRCLAM dataset 6 (five iRobot Create robots, "
      "commanded velocities and a monocular camera's landmark sightings, about 900 s each, "
      "Vicon truth) and UTIAS Lost in the Woods (wheel odometry and a laser's landmark "
      "readings). Each run is what a user gets: <code>omniloc import</code>, then <code>omniloc "
      "estimate RUN_DIR</code> with no config and no initial pose (the pose from the first "
      "landmark sightings; causal, the whole run, the importer's one parameter set per data "
      "set), then <code>omniloc evaluate --json</code> (" +
      p.text(base + "/script") + "'s steps, run by this report in process, in " +
      p.num(base + "/provenance/seconds", 1, "f1") + " s, from <code>" +
      p.text(base + "/provenance/data_dir") +
      "</code>). Errors are true minus estimate in the "
      "platform frame at the last scored row; rows before the pose was found, after the truth "
      "ends or across its gaps are counted and not scored. Where each parameter comes from, "
      "the targets and what is missing: " +
      p.docLink(p.at(base + "/doc").get<std::string>()) + ".");
  const Json& missing = p.at(base + "/missing");
  if (!missing.empty()) {
    std::string list;
    for (std::size_t k = 0; k < missing.size(); ++k) {
      list += (k == 0 ? "" : ", ") + p.text(base + "/missing/" + std::to_string(k));
    }
    p.raw("<p class=\"missing\">Not found in <code>" + p.text(base + "/provenance/data_dir") +
          "</code>, so not in the table: " + list + ".</p>\n");
  }
}

void beyond(Page& p) {
  p.heading(2, "beyond", "Beyond the thesis");
  overTime(p);
  consistencyMatrix(p);
  recordedData(p);
}

void footer(Page& p) {
  // The browser test reads these two attributes from the DOM after the load event.
  p.raw(
      "<script>window.addEventListener('load',function(){var i=document.images,ok=0,bad=0;"
      "for(var k=0;k<i.length;k++){if(i[k].complete&&i[k].naturalWidth>0){ok++;}else{bad++;}}"
      "document.body.setAttribute('data-images-loaded',ok);"
      "document.body.setAttribute('data-images-broken',bad);});</script>\n</body></html>\n");
}

}  // namespace

std::vector<std::string> reportFigureIds() {
  return {"fig2_3",         "fig2_4",    "fig3_1",        "fig3_2",        "fig3_3",
          "stereo_fig5_10", "fig6_1",    "stereo_fig6_2", "stereo_fig6_3", "stereo_fig6_4_6_5",
          "error_time",     "nees_time", "ellipses",      "delay"};
}

std::string reportPage(const Json& results, const FigureImages& images,
                       const std::string& doc_root) {
  Page p(results, images, doc_root);
  header(p);
  reproduction(p);
  chapter2(p);
  chapter3(p);
  chapter5(p);
  chapter6(p);
  beyond(p);
  footer(p);
  return p.str();
}

}  // namespace omniloc::cli
