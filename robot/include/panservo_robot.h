/* panservo_robot.h: the robot library (panservo/robot/robot.hpp) for firmware written in C
 * (docs/robot.md). The robot lives in storage the caller provides: no heap at all, no exception
 * or signal out of any call, no threads. Link the program with the C++ runtime
 * (panservo_robot is C++20 inside). */
#ifndef PANSERVO_ROBOT_H
#define PANSERVO_ROBOT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What the sensors give at one control tick (panservo::robot::Sensors). */
typedef struct panservo_sensors {
  double y[3], ydot[3];   /* camera pipeline: image coordinates of the features, their rates */
  int landmark;           /* non-zero: y and ydot usable */
  double theta, thetadot; /* gyro: heading [rad] and its rate */
  int heading;            /* non-zero: theta usable */
  double u1, alphadot;    /* encoders: forward speed [m/s], pan rate [rad/s] */
} panservo_sensors;

/* A command for the motors: u1dot = v1, alphaddot = v3, thetadot = u2; brake non-zero: bring
 * u1 and alphadot to zero (v1 = v3 = u2 = 0). */
typedef struct panservo_command {
  double v1, v3, u2;
  int brake;
} panservo_command;

/* The robot's program: callbacks with its own context pointer `user`. */
typedef struct panservo_robot_io {
  void* user;
  /* Up to n bytes that arrived, without waiting: their count, 0 when none, < 0 on failure. */
  long (*read)(void* user, uint8_t* buf, size_t n);
  /* Queue n bytes for sending: non-zero when all were. */
  int (*write)(void* user, const uint8_t* data, size_t n);
  /* The robot's monotonic clock [s]. */
  double (*now)(void* user);
  /* The latest measurement: non-zero when one was read. */
  int (*measure)(void* user, panservo_sensors* s);
  /* Drive the motors with *c until the next call (never non-finite). */
  void (*apply)(void* user, const panservo_command* c);
  /* The e-stop output: non-zero while an ESTOP from the host holds. May be null. */
  void (*estop)(void* user, int engaged);
} panservo_robot_io;

/* The link's settings; panservo_robot_init uses the default scene's sensor, navigation
 * function, gains and Upsilon2 (docs/robot.md). */
typedef struct panservo_robot_config {
  double period;           /* control period, announced in HELLO [s] (0.005) */
  double watchdog;         /* no valid command this long: brake [s] (0.2) */
  double heartbeat_period; /* [s] (0.1) */
  double hello_period;     /* HELLO while no host session [s] (0.5) */
  double session_timeout;  /* no frame from the host this long: the session ends [s] (1.0) */
  int telemetry_every;     /* onboard: one TELEMETRY every this many ticks (4) */
  int onboard;             /* non-zero: run the controller here, the host monitors */
} panservo_robot_config;

typedef struct panservo_robot panservo_robot;

/* Fills *c with the defaults. */
void panservo_robot_default_config(panservo_robot_config* c);
/* The bytes and alignment of the storage panservo_robot_init needs. */
size_t panservo_robot_size(void);
size_t panservo_robot_align(void);
/* Builds a robot in `storage` (at least panservo_robot_size() bytes, aligned to
 * panservo_robot_align()). Null when storage is too small or misaligned, an io callback other
 * than estop is missing, or the config is invalid; *error (when given) then says why. */
panservo_robot* panservo_robot_init(void* storage, size_t size, const panservo_robot_config* c,
                                    const panservo_robot_io* io, const char** error);
/* One control tick; the command applied is stored in *applied when given. */
void panservo_robot_step(panservo_robot* r, panservo_command* applied);
/* Between ticks: bytes in, the command to apply now applied. */
void panservo_robot_service(panservo_robot* r, panservo_command* applied);

/* The state a program logs (panservo_robot_state). */
typedef struct panservo_robot_state {
  int host_session, estopped, watchdog, onboard;
  unsigned events;         /* serial::RobotEvent bits since the last call, then cleared */
  uint64_t commands;       /* COMMANDs accepted */
  uint64_t stale_commands; /* refused as stale */
  uint64_t params_accepted, params_rejected;
  uint64_t watchdog_trips;
  uint64_t crc_errors;
  double k0, k1; /* gains in use */
} panservo_robot_state;
void panservo_robot_state_get(panservo_robot* r, panservo_robot_state* s);
/* Ends the robot (no heap to free: the storage is the caller's again). */
void panservo_robot_fini(panservo_robot* r);

#ifdef __cplusplus
}
#endif

#endif /* PANSERVO_ROBOT_H */
