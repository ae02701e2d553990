#include "reyes/frame/progress.h"

#include <exception>

namespace reyes {

namespace {

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

StageProgress::StageProgress(const Callback& callback, const char* stage, uint64_t total)
    : callback_(callback),
      stage_(stage),
      total_(total),
      uncaught_at_start_(std::uncaught_exceptions()) {
  if (!callback_) return;
  callback_(stage_, 0.0);
  next_report_ns_.store(now_ns() + std::chrono::nanoseconds(kProgressInterval).count());
}

StageProgress::~StageProgress() {
  // A stage left by an exception (a resource limit) did not finish: say nothing.
  if (!callback_ || std::uncaught_exceptions() > uncaught_at_start_) return;
  std::lock_guard<std::mutex> lock(report_);
  callback_(stage_, 1.0);
}

void StageProgress::advance(uint64_t items) {
  if (!callback_ || total_ == 0) return;
  const uint64_t done = done_.fetch_add(items, std::memory_order_relaxed) + items;
  const int64_t now = now_ns();
  if (now < next_report_ns_.load(std::memory_order_relaxed)) return;
  // One reporter at a time; the others carry on working instead of waiting.
  std::unique_lock<std::mutex> lock(report_, std::try_to_lock);
  if (!lock.owns_lock() || now < next_report_ns_.load(std::memory_order_relaxed)) return;
  next_report_ns_.store(now + std::chrono::nanoseconds(kProgressInterval).count(),
                        std::memory_order_relaxed);
  const double fraction = done >= total_ ? 1.0 : double(done) / double(total_);
  if (fraction < 1.0) callback_(stage_, fraction);
}

}  // namespace reyes
