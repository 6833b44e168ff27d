// Registers the "serial" back-end and the scene keys of its [link] section.
#include <stdexcept>

#include "panservo/app/registry.hpp"
#include "panservo/app/scene.hpp"
#include "panservo/serial/serial_backend.hpp"

namespace panservo::serial {

namespace {

BackendInstance make_serial(const Scene& scene, std::string_view arg) {
  SerialLinkConfig c = parse_serial_spec(arg);
  c.timeout = scene.positive("link.timeout", c.timeout);
  c.heartbeat_period = scene.positive("link.heartbeat", c.heartbeat_period);
  c.command_expiry = scene.number("link.command_expiry", c.command_expiry, 0.0, 65.0);
  c.period = scene.positive("link.period", c.period);
  return {std::make_unique<SerialBackend>(c, scene.sensor), c.period};
}

const bool keys_registered = [] {
  register_scene_keys({{"link.timeout", KeyType::number},
                       {"link.heartbeat", KeyType::number},
                       {"link.command_expiry", KeyType::number},
                       {"link.period", KeyType::number},
                       {"link.watchdog", KeyType::number},
                       {"link.rate", KeyType::number},
                       {"link.telemetry_every", KeyType::integer}});
  return true;
}();

const BackendRegistrar serial_registrar(
    "serial",
    "a robot over a serial line (docs/link.md): serial:PATH[@BAUD], e.g. "
    "serial:/dev/ttyUSB0@115200; wall-clock, the controller period is the robot's",
    make_serial);

}  // namespace

}  // namespace panservo::serial
