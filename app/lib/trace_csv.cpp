#include "panservo/app/trace_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace panservo {

namespace {

void put(std::FILE* f, double v) {
  if (std::isnan(v))
    std::fputs(",nan", f);
  else
    std::fprintf(f, ",%.10g", v);
}

}  // namespace

std::string CsvTraceWriter::header(const RobotBackend& backend) {
  std::string h =
      "t,p1,p2,theta,alpha,u1,alphadot,y1,y2,y3,phi,eta0,eta1,eta,v1,v3,u2,theta_r,e_norm,"
      "valid,status";
  for (int i = 0; i < backend.extra_count(); ++i) h += std::string(",") + backend.extra_name(i);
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

void CsvTraceWriter::on_sample(const Sample& s) {
  const ControllerOutput& o = s.out;
  const bool ok = o.status == Status::ok;
  const double na = std::nan("");
  std::fprintf(f_, "%.10g", s.t);
  for (double v :
       {s.x.p1, s.x.p2, s.x.theta, s.x.alpha, s.x.u1, s.x.alphadot, s.y[0], s.y[1], s.y[2]})
    put(f_, v);
  // Controller quantities exist only where the controller had a usable measurement.
  for (double v : {o.phi, o.eta0, o.eta1, o.eta}) put(f_, ok ? v : na);
  for (double v : {o.cmd.v1, o.cmd.v3, o.cmd.u2}) put(f_, v);
  put(f_, ok ? o.theta_r : na);
  put(f_, ok ? o.e.norm() : na);
  std::fprintf(f_, ",%d,%s", s.valid ? 1 : 0, to_string(o.status));
  for (int i = 0; i < extra_; ++i) put(f_, s.extra[i]);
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

}  // namespace panservo
