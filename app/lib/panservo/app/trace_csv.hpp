// Writes samples as CSV rows while a run goes (docs/trace.md lists the columns).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "panservo/core/runner.hpp"

namespace panservo {

class CsvTraceWriter final : public SampleSink {
 public:
  // Opens `path` for writing; throws std::runtime_error naming it when that fails.
  // Rows are flushed to the OS at least every `flush_ms` of wall time.
  CsvTraceWriter(const std::string& path, const RobotBackend& backend, int flush_ms = 100);
  ~CsvTraceWriter();
  CsvTraceWriter(const CsvTraceWriter&) = delete;
  CsvTraceWriter& operator=(const CsvTraceWriter&) = delete;

  void on_sample(const Sample& s) override;
  void flush();

  // The header line, without the newline.
  static std::string header(const RobotBackend& backend);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  int extra_ = 0;
  std::chrono::milliseconds flush_every_;
  std::chrono::steady_clock::time_point last_flush_;
};

}  // namespace panservo
