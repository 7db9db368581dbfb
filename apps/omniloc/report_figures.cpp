// `omniloc report`, step 3: the figures (report_figures.hpp).

#include "omniloc/report_figures.hpp"

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <vector>

namespace omniloc::cli {

namespace fs = std::filesystem;

namespace {

#ifndef OMNILOC_SOURCE_DIR
#define OMNILOC_SOURCE_DIR ""
#endif
#ifndef OMNILOC_REPORT_PYTHON
#define OMNILOC_REPORT_PYTHON ""
#endif

/// Single-quoted for /bin/sh.
std::string shellQuoted(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  }
  return out + "'";
}

bool importsMatplotlib(const std::string& python) {
  const std::string command =
      shellQuoted(python) + " -c 'import matplotlib, numpy' > /dev/null 2>&1";
  return std::system(command.c_str()) == 0;
}

std::optional<std::string> findPython() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("OMNILOC_PYTHON")) {
    candidates.emplace_back(env);  // the user's choice, and only it
  } else {
    candidates.emplace_back(OMNILOC_REPORT_PYTHON);
    candidates.emplace_back("python3");
    candidates.emplace_back("/usr/bin/python3");
  }
  for (const std::string& python : candidates) {
    if (!python.empty() && importsMatplotlib(python)) {
      return python;
    }
  }
  return std::nullopt;
}

fs::path executableDir() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  return error ? fs::path() : self.parent_path();
}

/// A file the report reads: $`env` when set (with `env_only`, only it), then `name` under
/// share/omniloc beside the installed executable, then `source_path` in the source tree.
std::optional<fs::path> findReportFile(const char* env, bool env_only, const std::string& name,
                                       const fs::path& source_path) {
  std::vector<fs::path> candidates;
  const char* given = std::getenv(env);
  if (given) {
    candidates.emplace_back(given);
  }
  if (!given || !env_only) {
    if (const fs::path dir = executableDir(); !dir.empty()) {
      candidates.push_back(dir.parent_path() / "share" / "omniloc" / name);
    }
    if (!std::string(OMNILOC_SOURCE_DIR).empty()) {
      candidates.push_back(fs::path(OMNILOC_SOURCE_DIR) / source_path);
    }
  }
  for (const fs::path& p : candidates) {
    if (fs::is_regular_file(p)) {
      return p;
    }
  }
  return std::nullopt;
}

std::optional<fs::path> findScript() {
  return findReportFile("OMNILOC_REPORT_FIGURES", false, "report_figures.py",
                        fs::path("scripts") / "report_figures.py");
}

std::string base64(const std::string& bytes) {
  static const char* const kDigits =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size())
      v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size())
      v |= static_cast<unsigned char>(bytes[i + 2]);
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kDigits[v & 63] : '=';
  }
  return out;
}

}  // namespace

FigureRun drawFigures(const fs::path& out, int jobs) {
  FigureRun run;
  const std::optional<std::string> python = findPython();
  if (!python) {
    run.notice =
        "no python3 with matplotlib and numpy was found (on Debian: apt-get install "
        "python3-matplotlib, or run scripts/setup.sh)";
    return run;
  }
  const std::optional<fs::path> script = findScript();
  if (!script) {
    run.notice = "scripts/report_figures.py was not found (set OMNILOC_REPORT_FIGURES)";
    return run;
  }
  run.python = *python;
  run.script = script->string();
  const auto start = std::chrono::steady_clock::now();
  const std::string command = shellQuoted(*python) + " " + shellQuoted(run.script) + " " +
                              shellQuoted(out.string()) + " --jobs " + std::to_string(jobs) +
                              " >&2";
  const int status = std::system(command.c_str());
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.drawn = status == 0;
  if (!run.drawn) {
    run.notice = "scripts/report_figures.py failed (exit status " + std::to_string(status) +
                 "; its messages are on the terminal); the figures it drew are shown";
  }
  return run;
}

FigureImages loadFigures(const fs::path& out) {
  FigureImages images;
  for (const std::string& id : reportFigureIds()) {
    std::ifstream in(out / "figures" / (id + ".png"), std::ios::binary);
    if (in) {
      images[id] = base64(std::string(std::istreambuf_iterator<char>(in), {}));
    }
  }
  return images;
}

std::string docRoot() {
  const fs::path source(OMNILOC_SOURCE_DIR);
  return !source.empty() && fs::is_directory(source / "docs") ? source.string() : std::string();
}

std::optional<fs::path> findConsistencyMatrix() {
  return findReportFile("OMNILOC_CONSISTENCY_MATRIX", true, "consistency-matrix.json",
                        fs::path("docs") / "consistency-matrix.json");
}

}  // namespace omniloc::cli
