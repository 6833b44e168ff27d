// The serial link's scene section, [link] (docs/link.md): read once with the scene.
#pragma once

namespace panservo::serial {

struct LinkSceneConfig {
  // The host (back-end "serial").
  double timeout = 0.1;         // no measurement this long: link lost [s]
  double heartbeat = 0.1;       // HEARTBEAT period [s]
  double command_expiry = 0.2;  // COMMAND expiry: the robot's watchdog for each command [s]
  double period = 0.005;        // nominal measurement period: the controller period [s]
  // The robot (panservo emulate).
  double watchdog = 0.2;    // brake when no fresh command this long [s]
  double rate = 200.0;      // MEASUREMENT rate [Hz]
  int telemetry_every = 0;  // onboard: one TELEMETRY per this many ticks; 0: rate / 50
};

}  // namespace panservo::serial

namespace panservo {
struct Scene;
}  // namespace panservo

namespace panservo::serial {
// The scene's [link] section.
const LinkSceneConfig& link_config(const Scene& s);
}  // namespace panservo::serial
