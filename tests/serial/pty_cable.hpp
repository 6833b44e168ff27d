// Test pseudo-terminals made with openpty(): a single pair, and a "cable" of two pairs joined by
// a relay thread (what socat does), whose two slave paths are the two ends of a serial line.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>

namespace panservo::test {

struct Pty {
  int master = -1, slave = -1;
  std::string path;
};

inline Pty open_pty() {
  Pty p;
  char name[128];
  termios tio{};
  cfmakeraw(&tio);
  if (openpty(&p.master, &p.slave, name, &tio, nullptr) != 0)
    throw std::runtime_error("openpty failed");
  p.path = name;
  fcntl(p.master, F_SETFL, fcntl(p.master, F_GETFL) | O_NONBLOCK);
  return p;
}

inline void close_pty(Pty& p) {
  if (p.master >= 0) ::close(p.master);
  if (p.slave >= 0) ::close(p.slave);
  p.master = p.slave = -1;
}

// Bytes written at one end's slave come out at the other's. The test keeps both slaves open
// itself, so either end may be opened and closed by processes at will; `connected(false)`
// drops every byte (a pulled cable).
class PtyCable {
 public:
  PtyCable() : a_(open_pty()), b_(open_pty()), relay_([this] { run(); }) {}
  ~PtyCable() {
    stop_ = true;
    relay_.join();
    close_pty(a_);
    close_pty(b_);
  }
  const std::string& a() const { return a_.path; }
  const std::string& b() const { return b_.path; }
  void connected(bool on) { connected_ = on; }

 private:
  void run() {
    unsigned char buf[4096];
    while (!stop_) {
      pollfd p[2] = {{a_.master, POLLIN, 0}, {b_.master, POLLIN, 0}};
      if (::poll(p, 2, 10) <= 0) continue;
      for (int i = 0; i < 2; ++i) {
        if (!(p[i].revents & POLLIN)) continue;
        const ssize_t n = ::read(p[i].fd, buf, sizeof buf);
        if (n > 0 && connected_) (void)!::write(p[1 - i].fd, buf, static_cast<std::size_t>(n));
      }
    }
  }

  Pty a_, b_;
  std::atomic<bool> stop_{false}, connected_{true};
  std::thread relay_;
};

}  // namespace panservo::test
