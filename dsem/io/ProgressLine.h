// One self-overwriting status line for long runs: step, simulated time, steps per second, ETA and
// an energy-balance text supplied by the caller. Silent unless the stream is a terminal, so logs
// and CI output stay clean; throttled so printing never costs measurable time.
#pragma once

#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <string>

namespace dsem
{
  class ProgressLine
  {
  public:
    // t_end: simulated time at which the run ends (for the ETA). enabled defaults to "stderr is a
    // terminal".
    ProgressLine(std::string label, double t_end, std::ostream &out, bool enabled);
    ProgressLine(std::string label, double t_end);
    ~ProgressLine();

    void update(std::size_t step, double time, const std::string &balance = "");
    // Prints the final state and ends the line.
    void finish(std::size_t step, double time, const std::string &balance = "");

    // The line as it would be printed (no terminal control characters); also for tests.
    std::string format(std::size_t step, double time, const std::string &balance) const;

    bool enabled() const { return enabled_; }
    static bool stderr_is_terminal();

  private:
    using Clock = std::chrono::steady_clock;
    double elapsed_seconds() const;

    std::string label_;
    double t_end_;
    std::ostream &out_;
    bool enabled_;
    bool printed_ = false;
    bool finished_ = false;
    Clock::time_point start_;
    Clock::time_point last_print_;
    std::size_t width_ = 0;
  };
} // namespace dsem
