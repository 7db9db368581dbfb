#pragma once
// What the dataset importers' targets check of an imported run: it holds what the run format
// promises, and written out (writeImportedRun) it reads back with the run's own readers.

#include "omniloc/io/dataset_import.hpp"

namespace omniloc::fuzz {

/// Finite values, increasing times (non-decreasing for sightings), sightings of mapped
/// landmarks only, valid sensor figures, and a report that counts what the run holds.
void checkImportedRun(const io::ImportedRun& run);

/// Writes the run into a scratch run directory and reads every file back.
void checkImportedRunReadsBack(const io::ImportedRun& run);

/// Both, for an import that succeeded.
inline void checkImport(const io::ImportedRun& run) {
  checkImportedRun(run);
  checkImportedRunReadsBack(run);
}

}  // namespace omniloc::fuzz
