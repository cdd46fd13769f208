// Deterministic random source for scene generation. std::mt19937_64's output sequence is fixed by the C++
// standard, but the std:: distributions and std::shuffle are implementation-defined, so this class derives
// every draw from the raw engine output itself: the same seed gives the same episode with any standard
// library.
//
// Thread-safety: not thread-safe; one instance per generation.
#ifndef EXS2D_SIM_TASKS_SEEDED_RANDOM_H_
#define EXS2D_SIM_TASKS_SEEDED_RANDOM_H_

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"

namespace exs2d::sim::tasks {

class SeededRandom final {
 public:
  // The stream depends on the seed and on a salt (the family name and split), so families and splits drawn
  // with the same seed are unrelated.
  SeededRandom(uint64_t seed, absl::string_view salt);

  // Uniform in [low, high).
  double Uniform(double low, double high);
  // Uniform integer in [low, high] (inclusive); low when high < low.
  int UniformInt(int low, int high);
  bool Bernoulli(double probability);

  template <typename T>
  void Shuffle(std::vector<T>& values) {
    for (int i = static_cast<int>(values.size()) - 1; i > 0; --i) {
      std::swap(values[i], values[UniformInt(0, i)]);
    }
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_SEEDED_RANDOM_H_
