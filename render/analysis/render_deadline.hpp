// The time limit of a render (RenderOptions::timeout_seconds, `lfedit render --timeout`): the
// deadline both backends check between their passes (GPU draws, CPU tiles), and the watchdog
// that catches a pass that never returns (a GLSL body that loops without end blocks inside the
// driver's draw or glFinish, where no check can run).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "lf/render.hpp"

namespace lf::detail {

// How long after the deadline the watchdog waits for a pass that is still running before it
// calls RenderOptions::on_hang: a quarter of the timeout, between 1 and 10 seconds.
double hang_grace_seconds(double timeout_seconds);

// "2 s", "0.5 s", "600 s": a timeout in messages.
std::string describe_seconds(double seconds);

class RenderDeadline {
 public:
  // `what` names the render in the message (the scene file); `unit` is what a pass is called
  // there ("pass" on the GPU, "tile" on the CPU); `hint` follows the message after "; ". The
  // clock starts now. No limit (and no watchdog) where options.timeout_seconds is 0.
  RenderDeadline(const RenderOptions& options, std::string what, std::string unit,
                 std::string hint);
  ~RenderDeadline();  // stops the watchdog
  RenderDeadline(const RenderDeadline&) = delete;
  RenderDeadline& operator=(const RenderDeadline&) = delete;

  bool limited() const { return timeout_s_ > 0.0; }
  // The clock starts again now (a GpuRenderer's later frames each get the whole timeout).
  void restart();
  void set_hint(std::string hint);
  // Before pass `k` (1-based) of `n`: throws the timeout lf::Error when the deadline has passed;
  // otherwise marks the pass as running for the watchdog until end_pass(). Thread-safe (CPU
  // tiles run on several threads at once).
  void begin_pass(int k, int n);
  void end_pass();
  // "WHAT: render did not finish within T s (pass K of N); HINT".
  std::string message(int k, int n) const;

 private:
  using Clock = std::chrono::steady_clock;
  void watch();

  double timeout_s_ = 0.0, grace_s_ = 0.0;
  std::string what_, unit_, hint_;
  std::function<void(const std::string&)> on_hang_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Clock::time_point deadline_;
  int running_ = 0;            // passes inside begin_pass .. end_pass
  int pass_ = 0, passes_ = 0;  // the last pass begun
  bool stop_ = false;
  std::thread watchdog_;  // started with the first pass where on_hang is set
};

// Brackets one pass: begin_pass on construction, end_pass on destruction (also when the pass
// throws).
class PassScope {
 public:
  PassScope(RenderDeadline& d, int k, int n) : d_(d) { d_.begin_pass(k, n); }
  ~PassScope() { d_.end_pass(); }
  PassScope(const PassScope&) = delete;
  PassScope& operator=(const PassScope&) = delete;

 private:
  RenderDeadline& d_;
};

}  // namespace lf::detail
