// libFuzzer entry point: any bytes into the frame parser and the message decoders.
#include <cstddef>
#include <cstdint>

#include "panservo/serial/messages.hpp"

using namespace panservo::wire;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Parser p;
  for (std::size_t i = 0; i < size; ++i) {
    if (!p.push(data[i])) continue;
    const Frame& f = p.frame();
    Hello h;
    MeasurementMsg m;
    CommandMsg c;
    Heartbeat hb;
    Estop e;
    Telemetry t;
    Params pa;
    pa.layout = {5, 3};  // the parameter table's PARAMS entries today (params_wire.hpp)
    Ack a;
    (void)(decode(f, h) || decode(f, m) || decode(f, c) || decode(f, hb) || decode(f, e) ||
           decode(f, t) || decode(f, pa) || decode(f, a));
  }
  return 0;
}
