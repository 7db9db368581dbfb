#pragma once
// Shared pieces of the readers' libFuzzer targets (docs/reliability.md, "Fuzzing").
//
// A target writes the fuzzer's bytes to a scratch file (the readers take paths), calls the
// reader, lets the errors the reader documents pass, and calls finding() for anything else: an
// undocumented exception, or a result that breaks what the reader promises (a non-finite value,
// a covariance that is not PSD, times out of order). ASan and UBSan report the rest.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace omniloc::fuzz {

/// A folder of this process's own (under the system's temp folder), removed at exit, so that
/// fuzzers run side by side (-jobs, -fork) never share a file.
const std::string& scratchDir();

/// scratchDir()/name (its folders created), holding exactly `bytes` afterwards.
std::string writeScratchFile(const std::string& name, std::string_view bytes);

/// Removes scratchDir()/name if it is there (a file an earlier input wrote).
void removeScratchFile(const std::string& name);

/// The fuzzer's input as text.
inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// The input cut into the files of a multi-file input (a data set's folder): parts are
/// separated by lines that read "%%" (fuzz/corpus/*_import/ holds examples). Always `count`
/// entries: parts past `count` are dropped, and a part the input lacks is nullopt (that file is
/// left out, which the reader must report).
std::vector<std::optional<std::string_view>> splitParts(std::string_view input, std::size_t count);

/// Prints what broke and the input's scratch path, then aborts: libFuzzer saves the input.
[[noreturn]] void finding(const std::string& what);

/// The name of the exception's dynamic type, demangled.
std::string typeName(const std::exception& e);

/// The lowest file descriptor free now (a reader that leaves one open takes it).
int lowestFreeDescriptor();

/// A finding when a descriptor that was free before a call (the lowest, `free_before`) is open
/// after it: the call leaked it. Names the file it is open on.
void requireNoDescriptorLeak(int free_before);

/// Runs `read`; an exception of one of the `Documented` types is an expected outcome of a bad
/// input, any other exception is a finding, and so is a file left open either way.
template <typename... Documented, typename Read>
void expectOnly(Read&& read) {
  const int free_before = lowestFreeDescriptor();
  try {
    read();
  } catch (const std::exception& e) {
    if (!(... || (dynamic_cast<const Documented*>(&e) != nullptr))) {
      finding("undocumented exception " + typeName(e) + ": " + e.what());
    }
  }
  requireNoDescriptorLeak(free_before);
}

void requireFinite(double value, const std::string& what);
void requireFinite(const Eigen::MatrixXd& value, const std::string& what);

/// Symmetric (to rounding) with no eigenvalue below -1e-9 of the largest: a covariance.
void requirePsd(const Eigen::MatrixXd& covariance, const std::string& what);

/// Strictly increasing over the finite entries (non-finite ones are skipped: the readers keep
/// them for the estimator to reject); with `allow_equal`, non-decreasing.
void requireOrderedTimes(const std::vector<double>& times, bool allow_equal,
                         const std::string& what);

/// The optional line numbers a reader hands back: one per row, increasing.
void requireLineNumbers(const std::vector<int>& lines, std::size_t rows, const std::string& what);

}  // namespace omniloc::fuzz
