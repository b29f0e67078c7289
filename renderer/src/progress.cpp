#include "penumbra/renderer/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace penumbra {

Progress::Progress(std::string label, long long total, bool enabled)
    : label_(std::move(label)), total_(total > 0 ? total : 1), enabled_(enabled),
      tty_(isatty(fileno(stderr))), start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::advance(long long n) {
  const long long done = done_.fetch_add(n) + n;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < std::chrono::milliseconds(500)) return;  // short work shows no bar
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  if (tty_ ? now - last_draw_ > std::chrono::milliseconds(100) : int(10 * done / total_) > last_decile_) {
    last_draw_ = now;
    draw(done, false);
  }
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  // Only a bar that was shown gets its final line.
  if (enabled_ && drawn_ && !(!tty_ && last_decile_ >= 10)) draw(done_.load(), true);
}

void Progress::draw(long long done, bool final) {
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = std::min(1.0, double(done) / total_);
  drawn_ = true;
  if (tty_) {
    const int width = 30, filled = int(frac * width);
    std::fprintf(stderr, "\r%s [%.*s%*s] %3.0f%% %.1fs", label_.c_str(), filled,
                 "==============================", width - filled, "", 100 * frac, secs);
    if (final) std::fputc('\n', stderr);
  } else {
    last_decile_ = int(10 * frac);
    std::fprintf(stderr, "%s: %3.0f%% (%.1fs)\n", label_.c_str(), 100 * frac, secs);
  }
  std::fflush(stderr);
}

}  // namespace penumbra
