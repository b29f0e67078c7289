// CPU seconds of the whole process (user + system, all threads): what a stage's CPU time
// is measured by, as the difference across it (the stages of one construction run one
// after another, each on both cores).
#pragma once
#include <sys/resource.h>
#include <time.h>

namespace penumbra {

inline double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// CPU seconds of the calling thread: what a part of a stage run by many tasks is summed
/// from (wall clock would count the time a loaded machine leaves the thread waiting).
inline double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace penumbra
