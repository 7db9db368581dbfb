#pragma once
// The omniloc::io errors a call throws, for tests that check what the message says.

#include <gtest/gtest.h>

#include "omniloc/io/input_error.hpp"

namespace omniloc::testing {

/// The InputError `read` throws; fails the test when it throws none.
template <typename Read>
io::InputError inputError(Read read) {
  try {
    read();
  } catch (const io::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError";
  return io::InputError("", 0, 0, "", "none");
}

/// The ConfigError `read` throws; fails the test when it throws none.
template <typename Read>
io::ConfigError configError(Read read) {
  try {
    read();
  } catch (const io::ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError";
  return io::ConfigError("", "", "none");
}

}  // namespace omniloc::testing
