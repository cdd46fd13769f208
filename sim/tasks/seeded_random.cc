#include "sim/tasks/seeded_random.h"

namespace exs2d::sim::tasks {
namespace {

// SplitMix64 finaliser: spreads nearby seeds over the whole state space.
uint64_t Mix(uint64_t value) {
  value += 0x9e3779b97f4a7c15ULL;
  value = (value ^ (value >> 30)) * 0xbf58476d1ce4e5b9ULL;
  value = (value ^ (value >> 27)) * 0x94d049bb133111ebULL;
  return value ^ (value >> 31);
}

// FNV-1a: a fixed, portable string hash (std::hash is implementation-defined).
uint64_t HashSalt(absl::string_view salt) {
  uint64_t hash = 0xcbf29ce484222325ULL;
  for (char c : salt) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

}  // namespace

SeededRandom::SeededRandom(uint64_t seed, absl::string_view salt)
    : engine_(Mix(Mix(seed) ^ HashSalt(salt))) {}

double SeededRandom::Uniform(double low, double high) {
  const double unit = static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0);  // 2^-53.
  return low + (high - low) * unit;
}

int SeededRandom::UniformInt(int low, int high) {
  if (high <= low) return low;
  const uint64_t range = static_cast<uint64_t>(high - low) + 1;
  // Rejection keeps the draw exactly uniform.
  const uint64_t limit = UINT64_MAX - UINT64_MAX % range;
  uint64_t value = engine_();
  while (value >= limit) value = engine_();
  return low + static_cast<int>(value % range);
}

bool SeededRandom::Bernoulli(double probability) { return Uniform(0.0, 1.0) < probability; }

}  // namespace exs2d::sim::tasks
