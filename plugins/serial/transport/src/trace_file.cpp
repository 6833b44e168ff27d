#include "panservo/serial/trace_file.hpp"

#include <cerrno>
#include <cstring>

namespace panservo::serial {

TraceFile::~TraceFile() {
  if (f_) std::fclose(f_);
}

bool TraceFile::open(const std::string& path) {
  f_ = std::fopen(path.c_str(), "w");
  return f_ != nullptr;
}

void TraceFile::failed() {
  error_ = std::strerror(errno);
}

bool TraceFile::flush_every(double t, double period) {
  if (t - last_flush_ < period) return true;
  if (std::fflush(f_) != 0 || std::ferror(f_)) {
    failed();
    return false;
  }
  last_flush_ = t;
  return true;
}

std::string TraceFile::close() {
  if (!f_) return error_;
  const bool flushed = std::fflush(f_) == 0 && !std::ferror(f_);
  if (!flushed && error_.empty()) error_ = std::strerror(errno);
  if (std::fclose(f_) != 0 && error_.empty()) error_ = std::strerror(errno);
  f_ = nullptr;
  return error_;
}

}  // namespace panservo::serial
