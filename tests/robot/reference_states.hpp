// Fixed inputs whose outputs every target must reproduce (docs/robot.md, "Same answers on
// every computer"): shared by robot_reference, robot_bench and the firmware test.
#pragma once

namespace panservo::test {

// Prints, one line each and exactly (each double's 64 bits in hex): the default controller at
// fixed states of V, then a closed loop of the ideal plant. Returns the number of lines.
int print_reference();

// Evaluates the default controller n times at the fixed states (for timing); returns a sum
// that depends on every evaluation.
double run_evaluations(int n);

}  // namespace panservo::test
