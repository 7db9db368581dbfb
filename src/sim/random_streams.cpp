#include "omniloc/sim/random_streams.hpp"

#include <cmath>

namespace omniloc {

namespace {

// SplitMix64 finaliser: decorrelates nearby (seed, source) pairs.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

RandomStream::RandomStream(std::uint64_t seed, NoiseSource source)
    : engine_(mix(mix(seed) ^ static_cast<std::uint64_t>(source))) {}

double RandomStream::normal(double variance) {
  return variance > 0.0 ? std::sqrt(variance) * unit_(engine_) : 0.0;
}

double RandomStream::uniform(double lo, double hi) {
  return lo + (hi - lo) * uniform_(engine_);
}

}  // namespace omniloc
