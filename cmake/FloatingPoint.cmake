# The floating-point policy (docs/robot.md, "Same answers on every computer"): every target,
# the x86-64 host included, evaluates the same operations in the same order, so the robot's
# controller gives the host's answers bit for bit.
#   -ffp-contract=off     no fused multiply-add (GCC fuses by default on aarch64 and on an FPU
#                         with FMA, such as the Cortex-M7's); x86-64 has no FMA in its base
#                         instruction set, so its code does not change
#   EIGEN_DONT_VECTORIZE  Eigen's SSE2 and NEON kernels sum in other orders than its scalar
#                         code; scalar on every target (Eigen's fixed-size types then need no
#                         16-byte alignment either)
# Global, not per target: Eigen's types must be laid out alike in every translation unit.
add_compile_options(-ffp-contract=off)
add_compile_definitions(EIGEN_DONT_VECTORIZE)
