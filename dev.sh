#!/usr/bin/env bash
# panservo's two set-up commands (README):
#   ./dev.sh run [ARGS...]   install what the main job needs, build it (not the tests), run it
#                            (ARGS go to panservo)
#   ./dev.sh test            install what the tests need too, build everything, run the whole
#                            test suite, and the core, scene, codec and replay tests under
#                            ASan + UBSan
#   ./dev.sh sanitize        the whole suite under ASan + UBSan (build-san/, docs/testing.md)
#   ./dev.sh package         the Debian packages panservo, python3-panservo and panservo-dev
#                            (build-deb/, docs/install.md)
#   ./dev.sh test-targets    the robot's side on a Cortex-M7 too: install the bare-metal
#                            toolchain and qemu-system-arm, build the firmware, run its tests
#                            (docs/robot.md; CI runs it after ./dev.sh test)
set -euo pipefail
cd "$(dirname "$0")"

# What the main job (panservo, its GUI, renderer, video and camera modules) needs; OpenCV as
# the modules it uses, not the meta package libopencv-dev (README, "Dependencies").
RUN_PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev libtomlplusplus-dev libcli11-dev libboost-dev
  libbox2d-dev
  libimgui-dev libstb-dev libglfw3-dev libegl-dev libegl1-mesa-dev libgl-dev libgl1-mesa-dri
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libopencv-calib3d-dev libapriltag-dev libspng-dev fonts-dejavu-core
)
# And what the tests, benchmarks and the Python module need; OpenCV's aruco for the detector
# comparison and the test that the tags are aruco's (docs/vision.md).
TEST_PACKAGES=(
  "${RUN_PACKAGES[@]}"
  libopencv-contrib-dev
  libgtest-dev libbenchmark-dev
  xvfb xauth xdotool socat clang-format strace help2man
  clang-14 libclang-rt-14-dev
  slurm-wlm munge parallel
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-pandas
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user
)
# The robot's Linux computers (arm64, armhf) are in the test set above; the microcontroller's
# bare-metal toolchain is a 412 MB download (2.5 GB installed), for ./dev.sh test-targets.
TARGET_PACKAGES=(
  "${TEST_PACKAGES[@]}"
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib libnewlib-arm-none-eabi qemu-system-arm
)
# The robot targets each set-up cross-builds and tests (docs/robot.md, "Cross builds").
LINUX_TARGETS="aarch64-linux-gnu;arm-linux-gnueabihf"

# And what the Debian packages need: the Python module's, the man page's and dpkg-shlibdeps.
PACKAGE_PACKAGES=(
  "${RUN_PACKAGES[@]}"
  pybind11-dev python3-dev python3-numpy help2man dpkg-dev file
)

# install_missing PKG...: apt-get install those that are not installed.
install_missing() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  echo "dev.sh: installing ${missing[*]}" >&2
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# build run|test|targets: configure build/ and build the main job only (no tests, benchmarks,
# Python module, fuzz target or robot targets: their packages are not installed by run), or
# everything with the robot's Linux computers, or also with its microcontroller.
build() {
  local on=ON cross="$LINUX_TARGETS"
  [ "$1" = run ] && on=OFF && cross=""
  [ "$1" = targets ] && cross="$LINUX_TARGETS;cortex-m7"
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPANSERVO_WITH_TESTS=$on \
    -DPANSERVO_WITH_PYTHON=$on -DPANSERVO_SERIAL_FUZZ=$on -DPANSERVO_CROSS_TARGETS="$cross" >/dev/null
  local targets=()
  [ "$1" = run ] && targets=(--target panservo panservo_video)
  cmake --build build -j"${JOBS:-2}" "${targets[@]}"
}

# Sanitized builds: ASan + UBSan with float-cast-overflow (PANSERVO_SANITIZE); a report fails
# the test; Mesa's one leak in every GL context is suppressed by name (tests/lsan.supp).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"

# The core, scene, codec and replay tests, sanitized, in a tree without render or GUI (quick).
sanitized_subset() {
  cmake -S . -B build-sanq -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPANSERVO_SANITIZE=ON \
    -DPANSERVO_WITH_RENDER=OFF -DPANSERVO_WITH_GUI=OFF -DPANSERVO_WITH_PYTHON=OFF >/dev/null
  cmake --build build-sanq -j"${JOBS:-2}" --target test_core test_app test_serial_codec \
    test_serial_link test_robot
  ctest --test-dir build-sanq --output-on-failure -j"${JOBS:-2}" \
    -R '^(NavigationFunction|SensorMap|Controller|ClosedLoop|Scene|ParamTable|Grid|Parser|Cobs|Messages|Replay|RobotLibrary|RobotCApi)\.'
}

case "${1:-}" in
  run)
    install_missing "${RUN_PACKAGES[@]}"
    build run
    shift
    exec build/panservo "$@"
    ;;
  test)
    install_missing "${TEST_PACKAGES[@]}"
    build test
    ctest --test-dir build --output-on-failure -j"${JOBS:-2}"
    sanitized_subset
    ;;
  test-targets)
    install_missing "${TARGET_PACKAGES[@]}"
    build targets
    ctest --test-dir build --output-on-failure -j"${JOBS:-2}" -R '^Firmware\.'
    ;;
  sanitize)
    install_missing "${TEST_PACKAGES[@]}"
    cmake -S . -B build-san -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPANSERVO_SANITIZE=ON \
      -DPANSERVO_WITH_PYTHON=OFF >/dev/null
    cmake --build build-san -j"${JOBS:-2}"
    # Mesa unloads its driver when a GL context ends, and LeakSanitizer could then not name the
    # driver's one leak (tests/lsan.supp) at exit: preloaded, the driver stays mapped.
    dri=$(ls /usr/lib/*/dri/swrast_dri.so 2>/dev/null | head -1 || true)
    if [ -n "$dri" ]; then
      export LD_PRELOAD="$dri" ASAN_OPTIONS="$ASAN_OPTIONS:verify_asan_link_order=0"
    fi
    ctest --test-dir build-san --output-on-failure -j"${JOBS:-2}"
    ;;
  package)
    install_missing "${PACKAGE_PACKAGES[@]}"
    # Without OpenCV's aruco (only the detector comparison's): the package then does not
    # depend on libopencv-contrib406 and its 41 packages.
    cmake -S . -B build-deb -DCMAKE_BUILD_TYPE=Release -DPANSERVO_WITH_TESTS=OFF \
      -DPANSERVO_WITH_PYTHON=ON -DPANSERVO_WITH_ARUCO=OFF >/dev/null
    cmake --build build-deb -j"${JOBS:-2}"
    (cd build-deb && cpack -G DEB)
    ls -l build-deb/*.deb
    ;;
  *)
    echo "usage: ./dev.sh run [ARGS...] | ./dev.sh test | ./dev.sh test-targets | ./dev.sh sanitize | ./dev.sh package" >&2
    exit 2
    ;;
esac
