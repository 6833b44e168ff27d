// Traces as CSV (docs/trace.md): one column table, the writer that streams samples while a run
// goes, and the reader that replay and the tools use.
#pragma once

#include <chrono>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "panservo/core/runner.hpp"

namespace panservo {

// One fixed column of a trace, in order: t, p1 .. status. Back-ends' extra columns follow.
struct TraceColumn {
  std::string_view name, help;
  double (*get)(const Sample&);
  bool controller = false;  // written as nan when the controller's status is not ok
  bool flag = false;        // written as 0 or 1
  bool status = false;      // written as the Status name
};
std::span<const TraceColumn> trace_columns();
// A fixed column by name, or null.
const TraceColumn* find_trace_column(std::string_view name);
// A fixed column's value as the CSV writes it: nan for a controller column when the status is
// not ok, 0 or 1 for a flag, the Status value for the status column.
double trace_value(const TraceColumn& c, const Sample& s);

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

// Writes the named fixed columns of a sample (no newline); `first` column without a comma.
void write_trace_columns(std::FILE* f, std::span<const TraceColumn* const> columns,
                         const Sample& s);

// A trace that cannot be read: what() names file, line and column.
class TraceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A trace read back: its header and its rows as numbers (status as its Status value, nan as
// NaN). A last row without its newline (a run cut by kill -9) is dropped.
struct TraceFile {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;  // the file line of each row, for messages
  // Index of a column; throws TraceError naming the file when `required` and it is absent.
  int column(std::string_view name, bool required = true) const;
};
TraceFile read_trace_csv(const std::string& path);

}  // namespace panservo
