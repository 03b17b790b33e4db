// The render's deadline and its watchdog (render_deadline.hpp).
#include "render_deadline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lf/error.hpp"

namespace lf::detail {

double hang_grace_seconds(double timeout_seconds) {
  return std::clamp(0.25 * timeout_seconds, 1.0, 10.0);
}

std::string describe_seconds(double seconds) {
  char buf[64];
  if (seconds == std::floor(seconds) && seconds < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f s", seconds);
  else
    std::snprintf(buf, sizeof buf, "%.3g s", seconds);
  return buf;
}

RenderDeadline::RenderDeadline(const RenderOptions& options, std::string what, std::string unit,
                               std::string hint)
    : timeout_s_(options.timeout_seconds),
      grace_s_(hang_grace_seconds(options.timeout_seconds)),
      what_(std::move(what)),
      unit_(std::move(unit)),
      hint_(std::move(hint)),
      on_hang_(options.on_hang) {
  restart();
}

RenderDeadline::~RenderDeadline() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
}

void RenderDeadline::restart() {
  if (!limited()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(timeout_s_));
  wake_.notify_all();
}

void RenderDeadline::set_hint(std::string hint) {
  std::lock_guard<std::mutex> lock(mutex_);
  hint_ = std::move(hint);
}

std::string RenderDeadline::message(int k, int n) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string m = what_ + ": render did not finish within " + describe_seconds(timeout_s_) + " (" +
                  unit_ + " " + std::to_string(k) + " of " + std::to_string(n) + ")";
  if (!hint_.empty()) m += "; " + hint_;
  return m;
}

void RenderDeadline::begin_pass(int k, int n) {
  if (!limited()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (Clock::now() < deadline_) {
      ++running_;
      pass_ = k;
      passes_ = n;
      if (on_hang_ && !watchdog_.joinable()) watchdog_ = std::thread([this] { watch(); });
      return;
    }
  }
  throw Error(message(k, n));
}

void RenderDeadline::end_pass() {
  if (!limited()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (running_ > 0) --running_;
}

// Sleeps until the deadline plus the grace; then, while a pass is running, calls on_hang (which
// lfedit render makes end the process). A pass that ends in time leaves the next begin_pass to
// throw, or the frame to finish.
void RenderDeadline::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto grace =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(grace_s_));
  while (!stop_) {
    const auto limit = deadline_ + grace;
    if (Clock::now() < limit) {
      wake_.wait_until(lock, limit);
      continue;
    }
    if (running_ > 0) {
      const int k = pass_, n = passes_;
      lock.unlock();
      on_hang_(message(k, n));
      return;  // on_hang returned (a test's callback): watch no more
    }
    wake_.wait_for(lock, std::chrono::milliseconds(50));
  }
}

}  // namespace lf::detail
