// SceneCache on its own: LRU hits, and coalescing of concurrent parses of one frame (the orchestrator's
// GroundSubtask calls may reach a replica while the DescribeScene of the same frame is still parsing it).
#include "services/grounding/backends/classical/scene_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"

namespace exs2d::grounding {
namespace {

SceneKey Key(uint64_t hash) {
  SceneKey key;
  key.pixels_hash = hash;
  key.width = 640;
  key.height = 480;
  return key;
}

// A parsed scene marked by `tag` (its 1x1 colour class), enough to tell results apart.
ParsedScene Scene(int tag) {
  const WorkspaceBounds bounds{0.0, 0.1, 0.0, 0.1, 0.0, 0.3};
  return ParsedScene{Heightmap{HeightmapGeometry::Create(bounds).value(), cv::Mat(), cv::Mat(), cv::Mat()},
                     cv::Mat(1, 1, CV_16S, cv::Scalar(tag)),
                     {}};
}

// Yields until `done` holds; the waiting is for other threads to reach a known point, never for time to pass.
template <typename Predicate>
void YieldUntil(Predicate done) {
  while (!done()) std::this_thread::yield();
}

TEST(SceneCacheTest, ConcurrentCallsOnOneFrameParseItOnce) {
  SceneCache cache(4);
  constexpr int kCallers = 4;
  std::atomic<int> parses{0};
  const SceneCache::Parse parse = [&]() -> absl::StatusOr<ParsedScene> {
    ++parses;
    // Hold the parse until every other caller is waiting on it.
    YieldUntil([&] { return cache.coalesced() == kCallers - 1; });
    return Scene(7);
  };
  std::vector<absl::StatusOr<std::shared_ptr<const ParsedScene>>> results(kCallers);
  std::vector<std::thread> threads;
  for (int i = 0; i < kCallers; ++i) {
    threads.emplace_back([&, i] { results[i] = cache.GetOrParse(Key(1), parse); });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(parses.load(), 1);
  EXPECT_EQ(cache.misses(), 1);
  EXPECT_EQ(cache.coalesced(), kCallers - 1);
  for (const auto& result : results) {
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_EQ(result->get(), results[0]->get());
  }
  // Cached afterwards: a later call is a hit and parses nothing.
  auto later = cache.GetOrParse(Key(1), parse);
  ASSERT_TRUE(later.ok());
  EXPECT_EQ(later->get(), results[0]->get());
  EXPECT_EQ(parses.load(), 1);
  EXPECT_EQ(cache.hits(), 1);
}

TEST(SceneCacheTest, AFailedParseReachesItsWaitersAndIsNotCached) {
  SceneCache cache(4);
  std::atomic<int> parses{0};
  const SceneCache::Parse failing = [&]() -> absl::StatusOr<ParsedScene> {
    ++parses;
    YieldUntil([&] { return cache.coalesced() == 1; });
    return absl::DeadlineExceededError("heightmap: deadline passed");
  };
  absl::StatusOr<std::shared_ptr<const ParsedScene>> first, second;
  std::thread a([&] { first = cache.GetOrParse(Key(2), failing); });
  std::thread b([&] { second = cache.GetOrParse(Key(2), failing); });
  a.join();
  b.join();
  EXPECT_EQ(parses.load(), 1);
  EXPECT_TRUE(absl::IsDeadlineExceeded(first.status())) << first.status();
  EXPECT_TRUE(absl::IsDeadlineExceeded(second.status())) << second.status();
  auto retried = cache.GetOrParse(Key(2), [] { return absl::StatusOr<ParsedScene>(Scene(3)); });
  ASSERT_TRUE(retried.ok());
  EXPECT_EQ((*retried)->color_class.at<int16_t>(0, 0), 3);
}

TEST(SceneCacheTest, AParseOfAnotherFrameDoesNotWait) {
  SceneCache cache(4);
  absl::Notification other_done;
  // The first frame's parse finishes only after the second frame's whole call has returned: if that call
  // waited for the first parse, this test would never end.
  std::thread slow([&] {
    auto scene = cache.GetOrParse(Key(10), [&]() -> absl::StatusOr<ParsedScene> {
      other_done.WaitForNotification();
      return Scene(10);
    });
    EXPECT_TRUE(scene.ok());
  });
  auto other = cache.GetOrParse(Key(11), [] { return absl::StatusOr<ParsedScene>(Scene(11)); });
  other_done.Notify();
  slow.join();
  ASSERT_TRUE(other.ok());
  EXPECT_EQ((*other)->color_class.at<int16_t>(0, 0), 11);
  EXPECT_EQ(cache.coalesced(), 0);
}

TEST(SceneCacheTest, CapacityZeroParsesEveryCall) {
  SceneCache cache(0);
  int parses = 0;
  const SceneCache::Parse parse = [&]() -> absl::StatusOr<ParsedScene> {
    ++parses;
    return Scene(1);
  };
  ASSERT_TRUE(cache.GetOrParse(Key(5), parse).ok());
  ASSERT_TRUE(cache.GetOrParse(Key(5), parse).ok());
  EXPECT_EQ(parses, 2);
  EXPECT_EQ(cache.hits(), 0);
}

}  // namespace
}  // namespace exs2d::grounding
