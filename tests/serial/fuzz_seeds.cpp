// Prepares a run of the parser's fuzz target: SEEDS and CORPUS are made empty, and SEEDS gets
// one valid frame of every message type and a stream of several frames with garbage, a
// corrupted byte and a cut frame among them, so that libFuzzer starts from inputs that reach
// every decoder. CORPUS is where the fuzzer keeps what it finds.
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "panservo/serial/messages.hpp"
#include "sample_messages.hpp"

using namespace panservo::wire;

namespace {

using Bytes = std::vector<std::uint8_t>;

template <class M>
Bytes wire_of(Encoder& e, const M& m) {
  Bytes out(kMaxWire);
  out.resize(e.encode(m, out.data()));
  return out;
}

bool write_file(const std::string& path, const Bytes& b) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(b.data(), 1, b.size(), f) == b.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SEEDS CORPUS\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  for (const char* d : {argv[1], argv[2]}) {
    std::error_code ec;
    std::filesystem::remove_all(d, ec);
    std::filesystem::create_directories(d, ec);
    if (ec) {
      std::fprintf(stderr, "%s: cannot make %s: %s\n", argv[0], d, ec.message().c_str());
      return 1;
    }
  }
  Encoder e;
  Hello hello;
  hello.role = Role::robot;
  hello.flags = kHelloReply;
  hello.period_us = 2000;
  const MeasurementMsg meas = sample_measurement();
  const CommandMsg cmd = sample_command();
  Heartbeat hb;
  hb.time_us = 1000;
  hb.echo_us = 900;
  hb.echo_age_us = 50;
  hb.state = 0x09;
  Estop estop;
  Telemetry tel;
  tel.flags = 0x23;
  tel.y = meas.y;
  tel.phi = 0.3f;
  tel.eta = 0.2f;
  Params params;
  params.layout = {5, 3};  // the layout of the parameter table's PARAMS entries today
  Ack ack;
  ack.acked_seq = 7;

  const std::vector<std::pair<std::string, Bytes>> seeds = {
      {"hello", wire_of(e, hello)},   {"measurement", wire_of(e, meas)},
      {"command", wire_of(e, cmd)},   {"heartbeat", wire_of(e, hb)},
      {"estop", wire_of(e, estop)},   {"telemetry", wire_of(e, tel)},
      {"params", wire_of(e, params)}, {"ack", wire_of(e, ack)},
  };
  Bytes stream = {0x00, 0x13, 0x37, 0xff};  // a delimiter, then garbage
  for (const auto& [name, b] : seeds) {
    if (!write_file(dir + "/" + name, b)) {
      std::fprintf(stderr, "%s: cannot write %s\n", argv[0], (dir + "/" + name).c_str());
      return 1;
    }
    stream.insert(stream.end(), b.begin(), b.end());
  }
  Bytes damaged = wire_of(e, meas);
  damaged[10] ^= 0x40;  // a CRC error
  stream.insert(stream.end(), damaged.begin(), damaged.end());
  const Bytes last = wire_of(e, cmd);
  stream.insert(stream.end(), last.begin(), last.begin() + 9);  // cut: no delimiter
  if (!write_file(dir + "/stream", stream)) {
    std::fprintf(stderr, "%s: cannot write %s/stream\n", argv[0], dir.c_str());
    return 1;
  }
  return 0;
}
