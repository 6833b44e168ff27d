/* The robot library's C header compiles in C and its archive links. */
#include "panservo_robot.h"

int main(void) {
  return 0;
}
