// Child processes of a test and the files they write: a child is ended whatever happens to the
// test, waits poll for what they need instead of sleeping, traces are read by column name.
#pragma once

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "common/process.hpp"

namespace panservo::test {

using Clock = std::chrono::steady_clock;

// Waits for the child to end, `timeout` seconds at most: its exit status (128 + signal when a
// signal ended it), or -1 when it is still running.
inline int reap(pid_t pid, double timeout) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout);
  int st = 0;
  for (;;) {
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (r < 0) return 255;  // not our child any more
    if (Clock::now() >= until) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// A child process of a test. It is ended whatever happens to the test (a failed ASSERT returns
// early): the destructor sends SIGTERM, waits up to 3 s, then SIGKILL, and reaps it.
struct Proc {
  pid_t pid = -1;
  std::string out;  // stdout and stderr
  Clock::time_point started;

  Proc() = default;
  Proc(const Proc&) = delete;
  Proc& operator=(const Proc&) = delete;
  Proc(Proc&& o) noexcept
      : pid(std::exchange(o.pid, -1)), out(std::move(o.out)), started(o.started) {}
  Proc& operator=(Proc&& o) noexcept {
    if (this != &o) {
      end();
      pid = std::exchange(o.pid, -1);
      out = std::move(o.out);
      started = o.started;
    }
    return *this;
  }
  ~Proc() { end(); }

  // SIGTERM, up to 3 s, SIGKILL; reaped. The exit status, as reap() gives it; -1 when killed.
  int end() {
    if (pid <= 0) return -1;
    kill(pid, SIGTERM);
    int code = reap(pid, 3);
    if (code < 0) {
      kill(pid, SIGKILL);
      reap(pid, 60);
    }
    pid = -1;
    return code;
  }
};

// Starts `args` (args[0] a program's path) with stdout and stderr to `out`.
inline Proc spawn_program(const std::vector<std::string>& args, const std::string& out) {
  Proc p;
  p.out = out;
  p.started = Clock::now();
  p.pid = spawn_process(args, out);
  return p;
}

// Exit status, or -1 when it had to be killed after `timeout` seconds.
inline int wait_exit(Proc& p, double timeout) {
  const int code = reap(p.pid, timeout);
  if (code >= 0) {
    p.pid = -1;
    return code;
  }
  kill(p.pid, SIGKILL);
  reap(p.pid, 60);
  p.pid = -1;
  return -1;
}

inline void kill9(Proc& p) {
  kill(p.pid, SIGKILL);
  reap(p.pid, 60);
  p.pid = -1;
}

inline int stop(Proc& p) {
  return p.end();
}

// Whatever the machine's load, a test waits for what it needs to have happened rather than
// sleeping a fixed time: polls `cond` every 10 ms, for `timeout` seconds at most (generous:
// under a sanitizer the emulator needs seconds to start). False when it never held.
template <class Cond>
bool wait_until(Cond cond, double timeout = 60) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout);
  while (!cond()) {
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

inline int count(const std::string& hay, const std::string& needle) {
  int n = 0;
  for (auto at = hay.find(needle); at != std::string::npos; at = hay.find(needle, at + 1)) ++n;
  return n;
}

// Waits until the output of `p` says `text` (at least `n` times).
inline bool wait_for_output(const Proc& p, const std::string& text, int n = 1,
                            double timeout = 60) {
  return wait_until([&] { return count(slurp(p.out), text) >= n; }, timeout);
}

struct Csv {
  std::vector<std::string> head;
  std::vector<std::vector<double>> rows;
  bool cut = false;  // the last line had no newline
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double at(std::size_t r, const std::string& name) const { return rows[r][col(name)]; }
};

inline Csv read_csv(const std::string& path) {
  Csv c;
  const std::string all = slurp(path);
  std::istringstream in(all);
  std::string line;
  std::getline(in, line);
  std::istringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) c.head.push_back(h);
  c.cut = !all.empty() && all.back() != '\n';
  while (std::getline(in, line)) {
    if (in.eof() && c.cut) break;
    std::vector<double> row;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      row.push_back(end == cell.c_str() ? std::nan("") : v);
    }
    EXPECT_EQ(row.size(), c.head.size()) << path << ": " << line;
    c.rows.push_back(row);
  }
  return c;
}

// The last complete row of a CSV being written, by column name; empty while there is none.
inline std::map<std::string, double> last_row(const std::string& path) {
  const std::string text = slurp(path);
  std::map<std::string, double> row;
  const auto head_end = text.find('\n');
  const auto end = text.rfind('\n');
  if (head_end == std::string::npos || end == head_end) return row;
  const auto begin = text.rfind('\n', end - 1) + 1;
  std::istringstream hs(text.substr(0, head_end)), ls(text.substr(begin, end - begin));
  for (std::string h, cell; std::getline(hs, h, ',') && std::getline(ls, cell, ',');)
    row[h] = std::strtod(cell.c_str(), nullptr);
  return row;
}

// Complete rows written so far.
inline int rows_written(const std::string& path) {
  return std::max(0, count(slurp(path), "\n") - 1);
}

}  // namespace panservo::test
