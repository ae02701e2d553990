// Progress within a long stage: workers count the items they finish (grids, rows) and the
// settings' progress callback hears about it at most every kProgressInterval, from one thread
// at a time, so a terminal line can move while the stage runs without slowing it down.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>

namespace reyes {

class StageProgress {
 public:
  using Callback = std::function<void(const char*, double)>;
  static constexpr std::chrono::milliseconds kProgressInterval{100};

  // Reports (stage, 0) at once. `total` items make up the stage (0: nothing to count).
  StageProgress(const Callback& callback, const char* stage, uint64_t total);
  // Reports (stage, 1) unless the callback is empty or the stage is left by an exception.
  ~StageProgress();
  StageProgress(const StageProgress&) = delete;
  StageProgress& operator=(const StageProgress&) = delete;

  // Called by any worker when it has finished `items` more items; cheap when nobody listens.
  void advance(uint64_t items = 1);

 private:
  const Callback& callback_;
  const char* stage_;
  uint64_t total_;
  int uncaught_at_start_;
  std::atomic<uint64_t> done_{0};
  std::atomic<int64_t> next_report_ns_{0};
  std::mutex report_;
};

}  // namespace reyes
