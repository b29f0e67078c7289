// A progress bar on stderr for long work: redrawn in place on a terminal, a line every
// 10% otherwise (so CI logs stay readable); nothing for work done within half a second.
// Thread-safe.
#pragma once
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace penumbra {

class Progress {
 public:
  Progress(std::string label, long long total, bool enabled = true);
  ~Progress();
  void advance(long long n = 1);
  void finish();

 private:
  void draw(long long done, bool final);
  std::string label_;
  long long total_;
  bool enabled_, tty_, finished_ = false, drawn_ = false;
  std::atomic<long long> done_{0};
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

}  // namespace penumbra
