// A robot program's trace file (panservo emulate, panservo-robotd): written row by row, flushed
// every so often, closed at the end, and the error that stopped it kept, so that a trace cut
// short (a full disk) is never taken for a whole one.
#pragma once

#include <cstdio>
#include <string>

namespace panservo::serial {

class TraceFile {
 public:
  TraceFile() = default;
  TraceFile(const TraceFile&) = delete;
  TraceFile& operator=(const TraceFile&) = delete;
  ~TraceFile();

  // Opens `path` for writing: false when it cannot (errno says why).
  bool open(const std::string& path);
  bool is_open() const { return f_ != nullptr; }
  std::FILE* file() const { return f_; }

  // Whether no write has failed yet.
  bool ok() const { return error_.empty(); }
  // A write failed: errno says why.
  void failed();
  // Flushes when `period` has passed since the last flush at time `t`: false when it failed.
  bool flush_every(double t, double period);
  // Flushes and closes: why writing failed (the first error), or empty.
  std::string close();

 private:
  std::FILE* f_ = nullptr;
  double last_flush_ = 0;
  std::string error_;
};

}  // namespace panservo::serial
