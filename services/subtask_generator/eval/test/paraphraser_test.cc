#include "services/subtask_generator/eval/paraphraser.h"

#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::subtask {
namespace {

TEST(ParaphraserTest, DeterministicPerSeedAndVaried) {
  const std::string instruction = "stack all the blocks on the gray zone";
  EXPECT_EQ(Paraphrase(instruction, 7), Paraphrase(instruction, 7));
  std::set<std::string> variants;
  for (uint64_t seed = 0; seed < 50; ++seed) variants.insert(Paraphrase(instruction, seed));
  EXPECT_GT(variants.size(), 10u);
}

}  // namespace
}  // namespace exs2d::subtask
