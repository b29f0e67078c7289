// Wall-clock seconds since a steady-clock time point: what every stage's statistics report.
#pragma once
#include <chrono>

namespace penumbra {

inline double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace penumbra
