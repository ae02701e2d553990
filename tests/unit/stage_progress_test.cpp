// StageProgress: workers on many threads count items; the callback hears a rising fraction at
// most every kProgressInterval, never from two threads at once, ending at exactly 1. Plain
// std::threads, so ThreadSanitizer sees every synchronization (scripts/sanitize tsan).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "reyes/frame/progress.h"

namespace reyes {
namespace {

TEST(StageProgress, ReportsARisingFractionFromOneThreadAtATime) {
  std::vector<double> seen;
  std::atomic<int> inside{0};
  bool overlapped = false;
  StageProgress::Callback callback = [&](const char* stage, double f) {
    // Relaxed, so this check adds no synchronization of its own: only StageProgress's may
    // order the callbacks (ThreadSanitizer reports `seen` otherwise).
    if (inside.fetch_add(1, std::memory_order_relaxed) != 0) overlapped = true;
    EXPECT_STREQ(stage, "work");
    seen.push_back(f);
    inside.fetch_sub(1, std::memory_order_relaxed);
  };
  const int items = 400, workers = 8;
  {
    StageProgress progress(callback, "work", items);
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w)
      threads.emplace_back([&] {
        for (int i = 0; i < items / workers; ++i) {
          std::this_thread::sleep_for(std::chrono::milliseconds(8));  // ~0.4 s in all
          progress.advance();
        }
      });
    for (std::thread& t : threads) t.join();
  }
  EXPECT_FALSE(overlapped);
  ASSERT_GE(seen.size(), 4u) << "the fraction did not move within the stage";
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);
  for (size_t i = 1; i + 1 < seen.size(); ++i) EXPECT_LT(seen[i], 1.0);
  // Throttled: far fewer reports than items.
  EXPECT_LT(seen.size(), size_t(items) / 4);
}

TEST(StageProgress, SilentWithoutACallbackAndNoEndAfterAnException) {
  StageProgress::Callback none;
  {
    StageProgress p(none, "x", 10);
    p.advance(5);
  }  // must not call anything
  std::vector<double> seen;
  StageProgress::Callback callback = [&](const char*, double f) { seen.push_back(f); };
  try {
    StageProgress p(callback, "failing", 10);
    throw std::runtime_error("limit");
  } catch (const std::runtime_error&) {
  }
  ASSERT_EQ(seen.size(), 1u);  // the start only: a stage left by an exception did not finish
  EXPECT_EQ(seen[0], 0.0);
}

}  // namespace
}  // namespace reyes
