#!/usr/bin/env bash
# Install.FromThePrefix: panservo as a user runs it after `cmake --install` (docs/install.md).
# It installs the build into a fresh prefix, moves the prefix elsewhere (nothing may depend on
# where it was installed), and from a folder outside the tree, with an environment scrubbed of
# every PANSERVO_* variable, runs each command once; with strace, no command may touch the
# source or build tree. Then the man page, the bash completion, find_package(panservo) and
# pkg-config from a small consumer project, and modules deleted after install.
# Usage: test_install.sh BUILD_DIR SOURCE_DIR VERSION PYTHON_DIR PYTHON|-
set -euo pipefail
[ $# -eq 5 ] || { echo "usage: $0 BUILD_DIR SOURCE_DIR VERSION PYTHON_DIR PYTHON|-" >&2; exit 2; }
build=$1 src=$2 version=$3 pydir=$4 python=$5

R=$(mktemp -d "${TMPDIR:-/tmp}/panservo-install.XXXXXX")
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$R"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}

cmake --install "$build" --prefix "$R/staged" >"$R/install.log" || fail "cmake --install: $(cat "$R/install.log")"
mv "$R/staged" "$R/usr"
P=$R/usr
for f in bin/panservo lib/panservo/libpanservo_video.so lib/panservo/libpanservo_vision.so \
  share/panservo/scenes/default.toml share/panservo/sweeps/fig4.toml \
  share/panservo/baselines/check-default share/panservo/fonts/DejaVuSans.ttf \
  share/doc/panservo/copyright share/bash-completion/completions/panservo \
  share/man/man1/panservo.1; do
  [ -e "$P/$f" ] || fail "cmake --install did not install $f"
done
grep -q "^Files: assets/fonts/DejaVuSans.ttf" "$P/share/doc/panservo/copyright" ||
  fail "the copyright file has no stanza for the font"

mkdir "$R/work" "$R/home"
cd "$R/work"
# strace, when it is there and may trace: every file a command opens or looks at.
tracer=()
if command -v strace >/dev/null && strace -f -qq -o /dev/null true 2>/dev/null; then
  tracer=(strace -f -qq --seccomp-bpf -e trace=%file,%process -e signal=none -o)
else
  echo "note: no strace (Debian package strace): file accesses not checked"
fi
n=0
# run NAME CMD...: CMD with a scrubbed environment, its output in NAME.log, its file accesses
# (strace) in NAME.files; fails the test when it exits non-zero or touched the tree.
run() {
  local name=$1
  shift
  local t=()
  [ ${#tracer[@]} -gt 0 ] && t=("${tracer[@]}" "$R/$name.files")
  env -i PATH="$P/bin:/usr/bin:/bin" HOME="$R/home" LANG=C.UTF-8 TMPDIR="$R" \
    ${PYPATH:+PYTHONPATH=$PYPATH} "${t[@]}" "$@" >"$R/$name.log" 2>&1 ||
    fail "$name ($*) exited $?: $(tail -20 "$R/$name.log")"
  if [ ${#tracer[@]} -gt 0 ]; then
    local hit
    hit=$(grep -F -e "\"$src/" -e "\"$build/" "$R/$name.files" | head -3 || true)
    [ -z "$hit" ] || fail "$name touched the source or build tree: $hit"
  fi
  n=$((n + 1))
}

run version panservo --version
grep -qx "panservo $version" "$R/version.log" || fail "--version says $(cat "$R/version.log")"
run help panservo --help
scenes=$P/share/panservo/scenes
run sim panservo sim --scene "$scenes/pushed.toml" --set sim.duration=2 --trace sim.csv
[ "$(wc -l <sim.csv)" -gt 10 ] || fail "sim wrote $(wc -l <sim.csv) lines"
run render panservo render --scene "$scenes/default.toml" --duration 0.5 --fps 10 \
  --size 320x180 --out frames --video run.avi
[ "$(ls frames/*.png | wc -l)" -ge 5 ] && [ -s run.avi ] || fail "render wrote no frames or video"
printf '1 where scenes\n' >gui.txt
run gui panservo gui --headless --frames 3 --size 640x360 --script gui.txt --screenshot gui.png
[ -s gui.png ] || fail "gui --headless wrote no screenshot"
# File > Bundled scenes lists the installed scenes, all of them.
listed=$(sed -n 's/^gui: bundled scene //p' "$R/gui.log" | sort)
[ "$listed" = "$(ls "$scenes"/*.toml | sort)" ] || fail "Bundled scenes: $listed"
run sweep panservo sweep --file "$P/share/panservo/sweeps/fig4.toml" \
  --grid terrain.slab_friction_scale=0.01,1 --starts 1 --set sim.duration=5 --out fig4 --jobs 2
# The file's two series, each with its scene found relative to the file, and their pairs.
[ -s fig4/paired.csv ] || fail "the sweep wrote no paired.csv"
for series in good-traction shifting-sheets; do
  [ "$(wc -l <"fig4/$series/runs.csv")" -eq 3 ] || fail "the sweep's $series did not run 2 runs"
done
[ -s fig4/plot_success_rate.png ] || fail "the sweep drew no plot"
run basin panservo basin --grid 4x4 --out basin --jobs 2
[ -s basin/basin.png ] || fail "basin wrote no basin.png"
run certify panservo certify --samples 500 --grid 8x8 --out certify
[ -s certify/map.png ] || fail "certify wrote no map.png"
run check panservo check --scene "$scenes/default.toml" \
  --baseline "$P/share/panservo/baselines/check-default" --report check
run board panservo vision board --out beacon.pdf
[ -s beacon.pdf ] || fail "vision board wrote no PDF"
run vision_sim panservo sim --scene "$scenes/vision.toml" --set sim.duration=1 --trace vision.csv
[ "$(wc -l <vision.csv)" -gt 10 ] || fail "the vision scene's trace is short"

# emulate on one end of a pseudo-terminal pair, link on the other.
if command -v socat >/dev/null; then
  socat pty,raw,echo=0,link="$R/ttyA" pty,raw,echo=0,link="$R/ttyB" &
  pids+=($!)
  for _ in $(seq 300); do [ -e "$R/ttyA" ] && [ -e "$R/ttyB" ] && break; sleep 0.1; done
  [ -e "$R/ttyB" ] || fail "socat made no pseudo-terminals"
  env -i PATH="$P/bin:/usr/bin:/bin" HOME="$R/home" panservo emulate --port "$R/ttyA" \
    >"$R/emulate.log" 2>&1 &
  emu=$!
  pids+=("$emu")
  for _ in $(seq 300); do grep -q " control" "$R/emulate.log" && break; sleep 0.1; done
  grep -q " control" "$R/emulate.log" || fail "emulate did not start: $(cat "$R/emulate.log")"
  run link panservo link --robot "serial:$R/ttyB@115200" --duration 2 --trace link.csv
  kill -TERM "$emu"
  wait "$emu" || fail "emulate exited $?: $(cat "$R/emulate.log")"
  [ "$(wc -l <link.csv)" -gt 10 ] || fail "link recorded $(wc -l <link.csv) lines"
else
  fail "socat is missing (Debian package socat): emulate + link not tried"
fi

# The Python module from the prefix: it finds the vision module installed beside it.
if [ "$python" != - ]; then
  PYPATH=$P/$pydir run python "$python" -c "
import sys, panservo
assert panservo.__file__.startswith(sys.argv[1]), panservo.__file__
assert panservo.__version__ == sys.argv[2], panservo.__version__
t = panservo.simulate(panservo.load_scene(sys.argv[1] + '/share/panservo/scenes/vision.toml'), duration=0.5)
print('vision scene', t.rows, 'rows')" "$P" "$version"
fi

# The man page names every subcommand; the completion completes them and their options.
for c in sim render gui sweep basin certify check vision emulate link; do
  grep -q "^\.SS \"panservo $c\"" "$P/share/man/man1/panservo.1" || fail "the man page has no $c"
done
complete_words() {  # the completions of the command line "$@" (the last word being typed)
  bash -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _panservo
           printf "%s\n" "${COMPREPLY[@]}"' _ "$P/share/bash-completion/completions/panservo" "$@"
}
[ "$(complete_words panservo si)" = sim ] || fail "completion of 'si': $(complete_words panservo si)"
# Each list read whole before grep looks at it: grep -q leaving early would cut the pipe, and
# pipefail would then fail the line whenever the writer had more to write.
has_word() {  # has_word WORD COMMAND-LINE...: WORD is one of the completions
  local want=$1 words
  shift
  words=$(complete_words "$@")
  grep -qx -- "$want" <<<"$words"
}
has_word --scene panservo sim --sc || fail "completion of 'sim --sc'"
has_word merge panservo sweep me || fail "completion of 'sweep me'"
has_word camera panservo render --view "" || fail "completion of --view's values"

# find_package(panservo) and pkg-config from a robot's own build.
cmake -S "$src/tests/install/consumer" -B "$R/consumer" -DCMAKE_PREFIX_PATH="$P" \
  -DCMAKE_BUILD_TYPE=Release >"$R/consumer.log" 2>&1 &&
  cmake --build "$R/consumer" >>"$R/consumer.log" 2>&1 || fail "consumer: $(tail -30 "$R/consumer.log")"
"$R/consumer/consumer" || fail "the consumer of panservo::core failed"
pc=$(find "$P" -name panservo.pc)
[ -n "$pc" ] || fail "no panservo.pc installed"
# shellcheck disable=SC2046
c++ -std=c++20 -o "$R/pc_consumer" "$src/tests/install/consumer/main.cpp" \
  $(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs panservo) ||
  fail "pkg-config --cflags --libs panservo did not build the consumer"
"$R/pc_consumer" || fail "the pkg-config consumer failed"
# The robot's link library, when the build has it: panservo::robot and panservo-robot.pc.
if [ -n "$(find "$P" -name libpanservo_robot.a)" ]; then
  [ -x "$R/consumer/robot_consumer" ] || fail "libpanservo_robot.a installed but no panservo::robot"
  "$R/consumer/robot_consumer" || fail "the consumer of panservo::robot failed"
  # shellcheck disable=SC2046
  c++ -x c "$src/tests/install/consumer/robot.c" -x none -o "$R/pc_robot" \
    $(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs panservo-robot) ||
    fail "pkg-config --cflags --libs panservo-robot did not build the robot consumer"
  echo "panservo::robot and panservo-robot.pc link"
fi

# A module deleted after install: named, with what provides it; exit 1. --version and --help
# need no module.
rm "$P/lib/panservo/libpanservo_vision.so" "$P/lib/panservo/libpanservo_video.so"
tracer=()
run version_nomod panservo --version
run help_nomod panservo sim --help
missing() {  # missing NAME FILE CMD...: CMD exits 1 naming FILE, its target and its package
  local name=$1 file=$2 rc=0 target
  shift 2
  target=${file#lib}
  env -i PATH="$P/bin:/usr/bin:/bin" HOME="$R/home" "$@" >"$R/$name.log" 2>&1 || rc=$?
  [ $rc -eq 1 ] || fail "$name exited $rc, not 1: $(cat "$R/$name.log")"
  grep -qF "$P/lib/panservo/$file" "$R/$name.log" && grep -q "Debian package panservo" "$R/$name.log" &&
    grep -q "target ${target%.so}" "$R/$name.log" || fail "$name: $(cat "$R/$name.log")"
  sed "s|$P|PREFIX|g" "$R/$name.log"
}
missing vision_gone libpanservo_vision.so panservo sim --scene "$scenes/vision.toml"
missing board_gone libpanservo_vision.so panservo vision board --out b.pdf
missing video_gone libpanservo_video.so panservo render --duration 0.2 --out f2 --video v.avi
echo "installed prefix: $n commands ran from $R/work with no build or source tree"
