#include <cstdio>

#include "panservo/serial/robot_link.hpp"

namespace panservo::serial {

int format_done_line(char* out, std::size_t size, const DoneLine& d, const RobotLinkStats& st,
                     const BodyState& x) {
  using U = unsigned long long;
  char steps[48] = "";
  if (d.steps >= 0) std::snprintf(steps, sizeof steps, " | steps %llu", static_cast<U>(d.steps));
  char refused[48] = "", unknown[48] = "";
  if (d.refusals) {
    std::snprintf(refused, sizeof refused, " (refused %llu)", static_cast<U>(st.params_rejected));
    std::snprintf(unknown, sizeof unknown, " | unknown %llu", static_cast<U>(st.unknown));
  }
  return std::snprintf(
      out, size,
      "%s: done at t=%.3f%s | commands %llu (stale %llu) | measurements %llu | telemetry %llu | "
      "watchdog trips %llu | estops %llu | params %llu%s | crc errors %llu%s | final p=(%.4f, "
      "%.4f) alpha %.4f u1 %.4f\n",
      d.who, d.t, steps, static_cast<U>(st.commands), static_cast<U>(st.stale_commands),
      static_cast<U>(st.measurements), static_cast<U>(st.telemetry),
      static_cast<U>(st.watchdog_trips), static_cast<U>(st.estops),
      static_cast<U>(st.params_accepted), refused, static_cast<U>(st.parser.crc_errors), unknown,
      x.p1, x.p2, x.alpha, x.u1);
}

int format_event_line(char* out, std::size_t size, RobotEvent e, const EventLine& l) {
  const char* what = "";
  const char* tail = "";  // what follows `what`: the PARAMS' values
  char buf[96] = "";
  switch (e) {
    case RobotEvent::session_opened:
      what = "host session opened";
      break;
    case RobotEvent::session_closed:
      what = "host session closed (host silent)";
      break;
    case RobotEvent::watchdog:
      std::snprintf(buf, sizeof buf, "watchdog: no valid command for %.0f ms, braking to a stop",
                    l.watchdog_s * 1e3);
      what = buf;
      break;
    case RobotEvent::estop_engaged:
      what = l.estop == wire::EstopReason::link_lost   ? "ESTOP engaged (host lost the link)"
             : l.estop == wire::EstopReason::host_exit ? "ESTOP engaged (host exit)"
                                                       : "ESTOP engaged (operator)";
      break;
    case RobotEvent::estop_released:
      what = "ESTOP released";
      break;
    case RobotEvent::schema_mismatch:
      what = "refused a host HELLO of another protocol or schema";
      break;
    case RobotEvent::params:
      what = "PARAMS accepted: ";
      tail = l.params;
      break;
  }
  const int n = std::snprintf(out, size, "%s: t=%.3f %s%s\n", l.who, l.t, what, tail);
  if (n >= 0 && static_cast<std::size_t>(n) >= size && size >= 2) out[size - 2] = '\n';  // cut
  return n;
}

}  // namespace panservo::serial
