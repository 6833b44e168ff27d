// Progress on standard error: a bar with the count, the rate and the time left, redrawn in
// place on a terminal (at most ten times a second), a line every tenth of the way otherwise.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace panservo {

class Progress {
 public:
  // `unit`: what is counted, plural ("frames", "runs").
  Progress(std::uint64_t total, const char* unit)
      : total_(total), unit_(unit), tty_(isatty(STDERR_FILENO) != 0) {}

  void update(std::uint64_t done) {
    const auto now = std::chrono::steady_clock::now();
    const bool last = done >= total_;
    if (tty_) {
      if (!last && now - shown_ < std::chrono::milliseconds(100)) return;
    } else {
      const std::uint64_t tenth = total_ >= 10 ? done * 10 / total_ : done;
      if (!last && static_cast<std::int64_t>(tenth) == last_tenth_) return;
      last_tenth_ = static_cast<std::int64_t>(tenth);
    }
    shown_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double rate = el > 0 ? static_cast<double>(done) / el : 0;
    const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0;
    constexpr std::uint64_t kWidth = 30;
    const std::uint64_t fill = total_ > 0 ? done * kWidth / total_ : kWidth;
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "%s[%s] %llu/%llu %s  %.1f %s/s  ETA %.1f s%s", tty_ ? "\r" : "",
                 bar.c_str(), static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(total_), unit_, rate, unit_, eta,
                 tty_ ? (last ? "\n" : "") : "\n");
    std::fflush(stderr);
  }

 private:
  std::uint64_t total_;
  const char* unit_;
  bool tty_;
  std::int64_t last_tenth_ = -1;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), shown_{};
};

}  // namespace panservo
