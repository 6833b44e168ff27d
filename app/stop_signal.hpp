// SIGINT and SIGTERM for the subcommands' long loops: the handler only records the signal; the
// loop finishes the row or frame in hand, closes its files and ends with 128 + the signal
// (130 for Ctrl-C, 143 for SIGTERM), as link, emulate and gui do.
#pragma once

#include <csignal>

namespace panservo {

class StopSignal {
 public:
  static void install() {
    std::signal(SIGINT, &StopSignal::on_signal);
    std::signal(SIGTERM, &StopSignal::on_signal);
  }
  static bool requested() { return got() != 0; }
  static int exit_status() { return 128 + got(); }

 private:
  static volatile std::sig_atomic_t& got() {
    static volatile std::sig_atomic_t signal_number = 0;
    return signal_number;
  }
  static void on_signal(int s) { got() = s; }
};

}  // namespace panservo
