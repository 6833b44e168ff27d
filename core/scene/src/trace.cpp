#include "panservo/scene/trace.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace panservo {

namespace {

// clang-format off
const TraceColumn kColumns[] = {
    {"t", "time [s]", [](const Sample& s) { return s.t; }},
    {"p1", "body and camera position [m]", [](const Sample& s) { return s.x.p1; }},
    {"p2", "body and camera position [m]", [](const Sample& s) { return s.x.p2; }},
    {"theta", "heading [rad], not wrapped", [](const Sample& s) { return s.x.theta; }},
    {"alpha", "camera pan angle in world coordinates [rad], not wrapped", [](const Sample& s) { return s.x.alpha; }},
    {"u1", "forward speed [m/s]", [](const Sample& s) { return s.x.u1; }},
    {"alphadot", "pan rate [rad/s]", [](const Sample& s) { return s.x.alphadot; }},
    {"y1", "the measurement the controller got (image coordinates)", [](const Sample& s) { return s.y[0]; }},
    {"y2", "", [](const Sample& s) { return s.y[1]; }},
    {"y3", "", [](const Sample& s) { return s.y[2]; }},
    {"phi", "navigation function at the measured z", [](const Sample& s) { return s.out.phi; }, true},
    {"eta0", "1 - cos theta_r (Proposition 1)", [](const Sample& s) { return s.out.eta0; }, true},
    {"eta1", "phi + |e|^2 / 2", [](const Sample& s) { return s.out.eta1; }, true},
    {"eta", "Upsilon2 eta0 + eta1", [](const Sample& s) { return s.out.eta; }, true},
    {"v1", "forward acceleration command (eq. 10)", [](const Sample& s) { return s.out.cmd.v1; }},
    {"v3", "pan acceleration command (eq. 10)", [](const Sample& s) { return s.out.cmd.v3; }},
    {"u2", "turn rate command (eq. 10)", [](const Sample& s) { return s.out.cmd.u2; }},
    {"theta_r", "heading error of eq. 6, wrapped into (-pi, pi]", [](const Sample& s) { return s.out.theta_r; }, true},
    {"e_norm", "|e| = |zdot - f|", [](const Sample& s) { return s.out.e.norm(); }, true},
    {"valid", "1 when the measurement was valid (landmark seen)", [](const Sample& s) { return s.valid ? 1.0 : 0.0; }, false, true},
    {"status", "why the controller gave its command", [](const Sample& s) { return static_cast<double>(s.out.status); }, false, false, true},
};
// clang-format on

constexpr Status kStatuses[] = {Status::ok, Status::invalid_measurement, Status::non_finite,
                                Status::outside_visible};

void put(std::FILE* f, double v, bool first) {
  if (!first) std::fputc(',', f);
  if (std::isnan(v))
    std::fputs("nan", f);
  else
    std::fprintf(f, "%.10g", v);
}

void put_column(std::FILE* f, const TraceColumn& c, const Sample& s, bool first) {
  if (c.status)
    std::fprintf(f, first ? "%s" : ",%s", to_string(s.out.status));
  else if (c.flag)
    std::fprintf(f, first ? "%d" : ",%d", trace_value(c, s) != 0 ? 1 : 0);
  else
    put(f, trace_value(c, s), first);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

double trace_value(const TraceColumn& c, const Sample& s) {
  if (c.flag) return c.get(s) != 0 ? 1 : 0;
  if (c.controller && s.out.status != Status::ok) return std::nan("");
  return c.get(s);
}

std::span<const TraceColumn> trace_columns() {
  return kColumns;
}

const TraceColumn* find_trace_column(std::string_view name) {
  for (const TraceColumn& c : kColumns)
    if (c.name == name) return &c;
  return nullptr;
}

std::string CsvTraceWriter::header(const RobotBackend& backend) {
  std::string h;
  for (const TraceColumn& c : kColumns) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  for (int i = 0; i < backend.extra_count(); ++i) {
    h += ',';
    h += backend.extra_name(i);
  }
  return h;
}

CsvTraceWriter::CsvTraceWriter(const std::string& path, const RobotBackend& backend, int flush_ms)
    : path_(path), extra_(backend.extra_count()), flush_every_(flush_ms) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot write the trace: " + std::strerror(errno));
  std::fprintf(f_, "%s\n", header(backend).c_str());
  last_flush_ = std::chrono::steady_clock::now();
}

CsvTraceWriter::~CsvTraceWriter() {
  if (f_) std::fclose(f_);
}

void write_trace_columns(std::FILE* f, std::span<const TraceColumn* const> columns,
                         const Sample& s) {
  bool first = true;
  for (const TraceColumn* c : columns) {
    put_column(f, *c, s, first);
    first = false;
  }
}

void CsvTraceWriter::on_sample(const Sample& s) {
  bool first = true;
  for (const TraceColumn& c : kColumns) {
    put_column(f_, c, s, first);
    first = false;
  }
  for (int i = 0; i < extra_; ++i) put(f_, s.extra[i], false);
  std::fputc('\n', f_);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_flush_ >= flush_every_) {
    std::fflush(f_);
    last_flush_ = now;
  }
}

void CsvTraceWriter::flush() {
  std::fflush(f_);
  if (std::ferror(f_)) throw std::runtime_error(path_ + ": error writing the trace");
}

int TraceFile::column(std::string_view name, bool required) const {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it != header.end()) return static_cast<int>(it - header.begin());
  if (required)
    throw TraceError(path + ":1: not a panservo trace: no column '" + std::string(name) + "'");
  return -1;
}

TraceFile read_trace_csv(const std::string& path) {
  TraceFile tf;
  tf.path = path;
  std::ifstream in(path);
  if (!in) throw TraceError(path + ": cannot open the trace");
  std::string line;
  // CRLF line ends (a trace edited on Windows) read as LF.
  const auto chomp = [](std::string& l) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
  };
  if (std::getline(in, line)) chomp(line);
  if (line.rfind("t,", 0) != 0)
    throw TraceError(path + ":1: not a panservo trace (the header must start with 't,')");
  tf.header = split(line);
  const int status = tf.column("status", false);
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    chomp(line);
    if (line.empty()) continue;
    // A trace cut by a crash or kill -9 ends in a row without its newline: keep what came
    // before it.
    if (in.eof()) break;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != tf.header.size())
      throw TraceError(path + ":" + std::to_string(lineno) + ": " + std::to_string(cells.size()) +
                       " columns, the header has " + std::to_string(tf.header.size()));
    std::vector<double> row(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string& s = cells[c];
      if (static_cast<int>(c) == status) {
        row[c] = std::nan("");
        for (Status k : kStatuses)
          if (s == to_string(k)) row[c] = static_cast<double>(k);
        if (std::isnan(row[c]))
          throw TraceError(path + ":" + std::to_string(lineno) + ": column 'status': '" + s +
                           "' is not a status");
        continue;
      }
      if (s == "nan") {
        row[c] = std::nan("");
        continue;
      }
      char* end = nullptr;
      row[c] = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0')
        throw TraceError(path + ":" + std::to_string(lineno) + ": column '" + tf.header[c] +
                         "': '" + s + "' is not a number");
    }
    tf.rows.push_back(std::move(row));
    tf.lines.push_back(lineno);
  }
  return tf;
}

}  // namespace panservo
