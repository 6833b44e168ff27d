// robot_reference: the reference lines of this build's target (reference_states.hpp).
#include <cstdio>

#include "reference_states.hpp"

int main() {
  const int n = panservo::test::print_reference();
  std::printf("lines %d\n", n);
  return std::fflush(stdout) == 0 && n > 20 ? 0 : 1;
}
