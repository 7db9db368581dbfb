// `omniloc import mrclam|litw DIR --out RUN_DIR`: a public data set of a robot that logs v and
// omega, converted to a run directory (docs/run-format.md). The work is in io/dataset_import.

#include <iostream>

#include "omniloc/commands.hpp"
#include "omniloc/io/dataset_import.hpp"

namespace omniloc::cli {

namespace {

io::ImportedRun importDataset(const ImportOptions& o) {
  if (o.dataset == "mrclam") {
    if (!o.robot) {
      throw UsageError("import mrclam: --robot N (1 to 5) is required");
    }
    return io::importMrclam(o.input, *o.robot);
  }
  if (o.dataset == "litw") {
    if (o.robot) {
      throw UsageError("import litw: the data set has one robot; drop --robot");
    }
    return io::importLostInTheWoods(o.input);
  }
  throw UsageError("import: unknown data set '" + o.dataset + "' (mrclam, litw)");
}

}  // namespace

int runImport(const ImportOptions& o) {
  try {
    // Everything is read and checked before the first file is written.
    const io::ImportedRun run = importDataset(o);
    io::writeImportedRun(o.out, run);
    std::cout << io::importSummary(run.report) << "  -> " << o.out << "\n";
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return kUsageErrorStatus;
  } catch (const std::exception& e) {
    std::cerr << "omniloc: error: " << e.what() << "\n";
    return kInputErrorStatus;
  }
}

}  // namespace omniloc::cli
