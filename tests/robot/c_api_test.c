/* panservo_robot.h used from C, as a robot's C firmware would: callbacks over a fixed
 * measurement, no line (reads nothing, writes into the void), the robot in static storage. */
#include <string.h>

#include "panservo_robot.h"

typedef struct io_state {
  panservo_sensors sensors;
  double t;
  panservo_command applied;
} io_state;

static long io_read(void* user, uint8_t* buf, size_t n) {
  (void)user;
  (void)buf;
  (void)n;
  return 0;
}
static int io_write(void* user, const uint8_t* data, size_t n) {
  (void)user;
  (void)data;
  (void)n;
  return 1;
}
static double io_now(void* user) {
  return ((io_state*)user)->t;
}
static int io_measure(void* user, panservo_sensors* s) {
  *s = ((io_state*)user)->sensors;
  return 1;
}
static void io_apply(void* user, const panservo_command* c) {
  ((io_state*)user)->applied = *c;
}

/* Runs `steps` ticks 5 ms apart; the last command applied in *out. 0 on success, and
 * *storage_refused = 1 when a storage one byte short was refused as it must be. */
int c_api_run(const panservo_sensors* s, int onboard, int steps, panservo_command* out,
              const char** error, int* storage_refused) {
  static _Alignas(16) unsigned char storage[16384];
  io_state st;
  panservo_robot_config cfg;
  panservo_robot_io io = {&st, io_read, io_write, io_now, io_measure, io_apply, 0};
  panservo_robot* r;
  int i;
  memset(&st, 0, sizeof st);
  st.sensors = *s;
  panservo_robot_default_config(&cfg);
  cfg.onboard = onboard;
  if (panservo_robot_size() > sizeof storage || panservo_robot_align() > 16) {
    *error = "the test's storage is too small";
    return 1;
  }
  *storage_refused =
      panservo_robot_init(storage, panservo_robot_size() - 1, &cfg, &io, error) == 0 && *error != 0;
  r = panservo_robot_init(storage, sizeof storage, &cfg, &io, error);
  if (!r) return 1;
  for (i = 0; i < steps; ++i) {
    st.t += 0.005;
    panservo_robot_step(r, out);
  }
  panservo_robot_fini(r);
  return 0;
}
