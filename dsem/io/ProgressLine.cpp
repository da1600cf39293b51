#include "dsem/io/ProgressLine.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <unistd.h>

namespace dsem
{
  namespace
  {
    std::string format_duration(double seconds)
    {
      if (!std::isfinite(seconds) || seconds < 0)
        return "--";
      const long s = static_cast<long>(seconds + 0.5);
      char text[32];
      if (s >= 3600)
        std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
      else if (s >= 60)
        std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
      else
        std::snprintf(text, sizeof text, "%lds", s);
      return text;
    }
  } // namespace

  ProgressLine::ProgressLine(std::string label, double t_end, std::ostream &out, bool enabled)
    : label_(std::move(label)), t_end_(t_end), out_(out), enabled_(enabled)
    , start_(Clock::now()), last_print_(start_)
  {}

  ProgressLine::ProgressLine(std::string label, double t_end)
    : ProgressLine(std::move(label), t_end, std::cerr, stderr_is_terminal())
  {}

  ProgressLine::~ProgressLine()
  {
    if (enabled_ && printed_ && !finished_)
      out_ << '\n' << std::flush;
  }

  bool ProgressLine::stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

  double ProgressLine::elapsed_seconds() const
  {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }

  std::string ProgressLine::format(std::size_t step, double time, const std::string &balance) const
  {
    const double elapsed = elapsed_seconds();
    const double rate = elapsed > 0 ? step / elapsed : 0.0;
    const double eta = (time > 0 && t_end_ > time) ? elapsed * (t_end_ - time) / time : 0.0;
    char text[256];
    std::snprintf(text, sizeof text, "%s step %zu  t = %.4e / %.4e  %.3g steps/s  elapsed %s  ETA %s",
                  label_.c_str(), step, time, t_end_, rate, format_duration(elapsed).c_str(),
                  format_duration(eta).c_str());
    std::string line = text;
    if (!balance.empty())
      line += "  " + balance;
    return line;
  }

  void ProgressLine::update(std::size_t step, double time, const std::string &balance)
  {
    if (!enabled_)
      return;
    const auto now = Clock::now();
    if (printed_ && now - last_print_ < std::chrono::milliseconds(250))
      return;
    last_print_ = now;
    const std::string line = format(step, time, balance);
    const std::size_t pad = width_ > line.size() ? width_ - line.size() : 0;
    out_ << '\r' << line << std::string(pad, ' ') << std::flush;
    width_ = line.size();
    printed_ = true;
  }

  void ProgressLine::finish(std::size_t step, double time, const std::string &balance)
  {
    if (!enabled_ || finished_)
      return;
    printed_ = false; // force the final print
    update(step, time, balance);
    out_ << '\n' << std::flush;
    finished_ = true;
  }
} // namespace dsem
