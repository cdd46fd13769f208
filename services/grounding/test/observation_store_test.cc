#include "services/grounding/observation_store.h"

#include <gtest/gtest.h>

#include <memory>

namespace exs2d::grounding {
namespace {

std::shared_ptr<const Observation> Frame(int value) {
  auto observation = std::make_shared<Observation>();
  observation->color_rgb8 = cv::Mat(2, 2, CV_8UC3, cv::Scalar(value, value, value));
  observation->depth_m = cv::Mat(2, 2, CV_32FC1, cv::Scalar(0.5));
  return observation;
}

TEST(ObservationStoreTest, KeepsTheMostRecentlyUsedUpToItsCapacity) {
  ObservationStore store(2);
  const auto a = Frame(1);
  const auto b = Frame(2);
  const auto c = Frame(3);
  store.Put("a", a);
  store.Put("b", b);
  EXPECT_EQ(store.Find("a"), a);  // a is now the most recent: b goes first.
  store.Put("c", c);
  EXPECT_EQ(store.Find("b"), nullptr);
  EXPECT_EQ(store.Find("a"), a);
  EXPECT_EQ(store.Find("c"), c);
  EXPECT_EQ(store.hits(), 3);
  EXPECT_EQ(store.misses(), 1);
}

TEST(ObservationStoreTest, PuttingAnIdAgainReplacesItsEntry) {
  ObservationStore store(2);
  store.Put("a", Frame(1));
  const auto newer = Frame(9);
  store.Put("a", newer);
  store.Put("b", Frame(2));
  EXPECT_EQ(store.Find("a"), newer);
  EXPECT_NE(store.Find("b"), nullptr);
}

TEST(ObservationStoreTest, CapacityZeroKeepsNothing) {
  ObservationStore store(0);
  EXPECT_FALSE(store.enabled());
  store.Put("a", Frame(1));
  EXPECT_EQ(store.Find("a"), nullptr);
}

}  // namespace
}  // namespace exs2d::grounding
