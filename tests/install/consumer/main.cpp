// The navigation function of the installed core: zero at the goal, in (0, 1) away from it.
#include <cstdio>

#include "panservo/core/nav.hpp"

int main() {
  const panservo::SensorModel m;
  const panservo::NfParams nf;
  const double at_goal = panservo::phi_z_value(m, nf, nf.z_goal);
  const double behind = panservo::phi_z_value(m, nf, {0.3, -3.0, 0.1});
  std::printf("phi at the goal %g, behind it %g\n", at_goal, behind);
  return at_goal == 0 && behind > 0 && behind < 1 ? 0 : 1;
}
