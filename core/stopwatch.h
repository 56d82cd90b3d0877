#pragma once

#include <chrono>

namespace geo {

/// The clock of every solve time, runtime and time limit: steady, so that a change of the
/// system time neither stretches a measurement nor ends a solve early.
using SteadyClock = std::chrono::steady_clock;

/// Wall time since a start (the construction), in seconds: BvpResult::solve_time_s, the
/// batch's elapsed time. A value: a copy measures from the same start.
class Stopwatch {
 public:
  Stopwatch() : started_(SteadyClock::now()) {}

  /// Seconds since the start.
  double elapsed_s() const {
    return std::chrono::duration<double>(SteadyClock::now() - started_).count();
  }
  /// The start + `seconds`: a time limit counted from the start. `seconds` must be finite and
  /// small enough not to overflow the clock (the options' max_time_s is at most a day,
  /// core/params.h kMaxTimeS).
  SteadyClock::time_point deadline_after(double seconds) const {
    return started_ + std::chrono::duration_cast<SteadyClock::duration>(
                          std::chrono::duration<double>(seconds));
  }

 private:
  SteadyClock::time_point started_;
};

/// Whether `deadline` has passed (SteadyClock::time_point::max() never does).
inline bool past(SteadyClock::time_point deadline) { return SteadyClock::now() > deadline; }

}  // namespace geo
