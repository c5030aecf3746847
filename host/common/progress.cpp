// Progress lines for long phases.
#include "common/progress.h"

#include "common/run_eta.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace tpde {

Progress::Progress(std::string phase, uint64_t total, ProgressSink sink, std::string unit)
    : phase_(std::move(phase)),
      unit_(std::move(unit)),
      total_(total),
      enabled_(sink.print && total > 0),
      tty_(isatty(2) != 0),
      monitor_(sink.monitor),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {
  check_cancel(monitor_);
}

Progress::~Progress() {
  if (enabled_ && tty_) print(done_.load(), true);
}

void Progress::add(uint64_t n) {
  if (!enabled_ && !monitor_) return;
  const uint64_t done = done_.fetch_add(n) + n;
  if (monitor_) {
    monitor_->check();
    // About every percent: the call that crosses a step reports it.
    const uint64_t step = std::max<uint64_t>(1, total_ / 100);
    if (monitor_->progress && ((done - n) / step != done / step || done == total_))
      monitor_->progress(phase_, std::min(done, total_), total_);
  }
  if (!enabled_) return;
  if (tty_) {
    auto now = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock() || now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    print(done, false);
  } else {
    int q = int(4 * done / total_);
    int seen = quarter_.load();
    while (q > seen && !quarter_.compare_exchange_weak(seen, q)) {
    }
    // Plain lines only for phases long enough to wait for.
    if (q > seen && std::chrono::steady_clock::now() - start_ > std::chrono::seconds(1)) print(done, false);
  }
}

void Progress::print(uint64_t done, bool final) {
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double rate = s > 0 ? done / s : 0, left = rate > 0 ? (double(total_) - double(done)) / rate : 0;
  int pct = int(100.0 * double(done) / double(total_));
  const std::string run = run_eta().after(left);  // the steps after this phase, where a solve has them
  if (tty_)
    std::fprintf(stderr, "\r%-10s %3d%%  %.3g %s/s  %.0f s left%s   %s", phase_.c_str(), pct, rate, unit_.c_str(), left,
                 run.c_str(), final ? "\n" : "");
  else
    std::fprintf(stderr, "tpde-cl: %s %d%% (%.3g %s/s, %.1f s%s)\n", phase_.c_str(), pct, rate, unit_.c_str(), s,
                 run.c_str());
  std::fflush(stderr);
}

}  // namespace tpde
