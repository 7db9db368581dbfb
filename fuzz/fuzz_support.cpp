#include "fuzz_support.hpp"

#include <cxxabi.h>
#include <fcntl.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <typeinfo>

namespace omniloc::fuzz {

namespace {

namespace fs = std::filesystem;

/// Owns the scratch folder; its destructor (at exit) removes it. A crash leaves it behind, with
/// the input that crashed, which is what one wants then.
class ScratchDir {
 public:
  ScratchDir()
      : path_(
            (fs::temp_directory_path() / ("omniloc-fuzz-" + std::to_string(::getpid()))).string()) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

const std::string& scratchDir() {
  static const ScratchDir dir;
  return dir.path();
}

std::string writeScratchFile(const std::string& name, std::string_view bytes) {
  const std::string path = scratchDir() + "/" + name;
  fs::create_directories(fs::path(path).parent_path());
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr ||
      (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file) != bytes.size()) ||
      std::fclose(file) != 0) {
    // Not a finding of the reader: the harness cannot run.
    std::perror(path.c_str());
    std::abort();
  }
  return path;
}

void removeScratchFile(const std::string& name) {
  std::error_code ignored;
  fs::remove(scratchDir() + "/" + name, ignored);
}

std::vector<std::optional<std::string_view>> splitParts(std::string_view input, std::size_t count) {
  std::vector<std::optional<std::string_view>> parts(count);
  std::size_t part = 0;
  std::size_t begin = 0;  // of the current part
  std::size_t at = 0;     // of the current line
  while (part < count && at <= input.size()) {
    const std::size_t end = std::min(input.find('\n', at), input.size());
    if (input.substr(at, end - at) == "%%") {
      parts[part++] = input.substr(begin, at - begin);
      begin = end + 1;
    } else if (end == input.size()) {
      parts[part++] = input.substr(begin);
      break;
    }
    at = end + 1;
  }
  return parts;
}

void finding(const std::string& what) {
  std::fprintf(stderr, "\n==omniloc-fuzz== FINDING: %s\n==omniloc-fuzz== scratch folder: %s\n",
               what.c_str(), scratchDir().c_str());
  std::fflush(stderr);
  std::abort();
}

std::string typeName(const std::exception& e) {
  const char* mangled = typeid(e).name();
  int status = 0;
  const std::unique_ptr<char, decltype(&std::free)> demangled(
      abi::__cxa_demangle(mangled, nullptr, nullptr, &status), &std::free);
  return status == 0 && demangled ? demangled.get() : mangled;
}

int lowestFreeDescriptor() {
  const int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::close(fd);
  }
  return fd;
}

void requireNoDescriptorLeak(int free_before) {
  const int free_now = lowestFreeDescriptor();
  if (free_before < 0 || free_now <= free_before) {
    return;
  }
  std::error_code ignored;
  const fs::path target = fs::read_symlink("/proc/self/fd/" + std::to_string(free_before), ignored);
  finding("file descriptor " + std::to_string(free_before) + " left open (on '" + target.string() +
          "')");
}

void requireFinite(double value, const std::string& what) {
  if (!std::isfinite(value)) {
    finding(what + " is not finite (" + std::to_string(value) + ")");
  }
}

void requireFinite(const Eigen::MatrixXd& value, const std::string& what) {
  if (!value.allFinite()) {
    finding(what + " has a non-finite entry");
  }
}

void requirePsd(const Eigen::MatrixXd& covariance, const std::string& what) {
  requireFinite(covariance, what);
  const double scale = 1.0 + covariance.cwiseAbs().maxCoeff();
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    finding(what + " is not symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance, Eigen::EigenvaluesOnly);
  const double smallest = solver.eigenvalues().minCoeff();
  if (smallest < -1e-9 * scale) {
    finding(what + " is not positive semi-definite (eigenvalue " + std::to_string(smallest) + ")");
  }
}

void requireOrderedTimes(const std::vector<double>& times, bool allow_equal,
                         const std::string& what) {
  bool have_previous = false;
  double previous = 0.0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (!std::isfinite(times[k])) {
      continue;
    }
    if (have_previous && (times[k] < previous || (!allow_equal && times[k] == previous))) {
      finding(what + ": time " + std::to_string(times[k]) + " of row " + std::to_string(k) +
              " after " + std::to_string(previous));
    }
    previous = times[k];
    have_previous = true;
  }
}

void requireLineNumbers(const std::vector<int>& lines, std::size_t rows, const std::string& what) {
  if (lines.size() != rows) {
    finding(what + ": " + std::to_string(lines.size()) + " line numbers for " +
            std::to_string(rows) + " rows");
  }
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (lines[k] < 1 || (k > 0 && lines[k] <= lines[k - 1])) {
      finding(what + ": line numbers out of order at row " + std::to_string(k));
    }
  }
}

}  // namespace omniloc::fuzz
