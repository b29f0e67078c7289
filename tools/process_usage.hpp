// What the bench tools report about their own process: peak memory and CPU time.
#pragma once
#include <sys/resource.h>

namespace penumbra {

/// The peak resident set size so far, MiB.
inline long peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

/// User + system CPU seconds of the process so far (all threads).
inline double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace penumbra
