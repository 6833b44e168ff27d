// Registers the "serial" back-end and the [link] section of the parameter table.
#include <stdexcept>

#include "panservo/scene/backends.hpp"
#include "panservo/scene/section.hpp"
#include "panservo/serial/link_config.hpp"
#include "panservo/serial/serial_backend.hpp"

namespace panservo::serial {

namespace {

using P = Param<LinkSceneConfig>;

const P kLink[] = {
    {{.key = "link.timeout",
      .def = 0.1,
      .range = {0.0, 60.0, true},
      .unit = "s",
      .label = "timeout",
      .help = "host: no measurement this long and the link is lost"},
     PANSERVO_FIELD(timeout)},
    {{.key = "link.heartbeat",
      .def = 0.1,
      .range = {0.0, 60.0, true},
      .unit = "s",
      .label = "heartbeat period",
      .help = "host: HEARTBEAT period"},
     PANSERVO_FIELD(heartbeat)},
    {{.key = "link.command_expiry",
      .def = 0.2,
      .range = {0.0, 65.0},
      .unit = "s",
      .label = "command expiry",
      .help = "host: each COMMAND's expiry, the robot's watchdog for it"},
     PANSERVO_FIELD(command_expiry)},
    {{.key = "link.period",
      .def = 0.005,
      .range = {0.0, 10.0, true},
      .unit = "s",
      .label = "controller period",
      .help = "host: nominal measurement period"},
     PANSERVO_FIELD(period)},
    {{.key = "link.watchdog",
      .def = 0.2,
      .range = {0.0, 60.0, true},
      .unit = "s",
      .label = "watchdog",
      .help = "robot (`emulate`): brake when no fresh command came for this long"},
     PANSERVO_FIELD(watchdog)},
    {{.key = "link.rate",
      .def = 200.0,
      .range = {0.0, 1e5, true},
      .unit = "Hz",
      .label = "measurement rate",
      .help = "robot (`emulate`): MEASUREMENT rate"},
     PANSERVO_FIELD(rate)},
    {{.key = "link.telemetry_every",
      .type = ParamType::integer,
      .def = 0,
      .range = {0.0, 1e6},
      .label = "telemetry every",
      .help = "robot (`emulate --onboard`): one TELEMETRY every this many ticks; 0: rate / 50"},
     PANSERVO_FIELD(telemetry_every)},
};

const bool kSection =
    register_section(SectionSpec<LinkSceneConfig>{"link", "Serial link (docs/link.md)", kLink});

BackendInstance make_serial(const Scene& scene, std::string_view arg) {
  SerialLinkConfig c = parse_serial_spec(arg);
  const LinkSceneConfig& l = link_config(scene);
  c.timeout = l.timeout;
  c.heartbeat_period = l.heartbeat;
  c.command_expiry = l.command_expiry;
  c.period = l.period;
  return {std::make_unique<SerialBackend>(c, scene.sensor), c.period};
}

const BackendRegistrar serial_registrar(
    "serial",
    "a robot over a serial line (docs/link.md): serial:PATH[@BAUD], e.g. "
    "serial:/dev/ttyUSB0@115200; wall-clock, the controller period is the robot's",
    make_serial, "link", BackendKind::robot);

}  // namespace

const LinkSceneConfig& link_config(const Scene& s) {
  (void)kSection;
  return s.section<LinkSceneConfig>("link");
}

}  // namespace panservo::serial
