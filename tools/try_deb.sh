#!/usr/bin/env bash
# The Debian packages as a user gets them (docs/install.md, "On a fresh Debian 12 root"): on a
# fresh root (debootstrap), `apt-get install ./panservo_*.deb` with its dependencies, the time
# from that command to the first rendered frame, then each command once. As root:
#   debootstrap --variant=minbase bookworm ROOT http://deb.debian.org/debian
#   tools/try_deb.sh ROOT build-deb/panservo_*.deb [build-deb/python3-panservo_*.deb]
# apt-get installs with --no-install-recommends, as dev.sh does; RECOMMENDS=1: with them, as a
# plain `apt-get install` does.
# It mounts proc, sys and dev in ROOT for the run and unmounts them at the end.
set -euo pipefail
[ $# -ge 2 ] && [ "$(id -u)" -eq 0 ] || {
  echo "usage (as root): $0 ROOT PANSERVO.deb [PYTHON3-PANSERVO.deb]" >&2
  exit 2
}
root=$(realpath "$1") deb=$2 pydeb=${3:-}
mount -t proc proc "$root/proc"
mount --rbind /sys "$root/sys"
mount --rbind /dev "$root/dev"
socat_pid=
finish() {
  [ -n "$socat_pid" ] && kill "$socat_pid" 2>/dev/null || true
  umount -R "$root/dev" "$root/sys" "$root/proc" 2>/dev/null || true
}
trap finish EXIT
# apt starts no daemons in the root.
printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
chmod +x "$root/usr/sbin/policy-rc.d"
mkdir -p "$root/tmp/deb"
cp "$deb" ${pydeb:+"$pydeb"} "$root/tmp/deb/"
in_root() { chroot "$root" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 "$@"; }

count() { in_root dpkg-query -W -f='${Status}\n' | grep -c "ok installed"; }
before=$(count)
usr_before=$(du -sm "$root/usr" | cut -f1)
rec=(--no-install-recommends)
[ "${RECOMMENDS:-0}" = 1 ] && rec=()
in_root apt-get update -qq
t0=$(date +%s.%N)
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${rec[@]}" \
  "/tmp/deb/$(basename "$deb")" >/dev/null
t1=$(date +%s.%N)
in_root panservo render --at 1 --out /tmp/first-frame >/dev/null
t2=$(date +%s.%N)
ls "$root"/tmp/first-frame/*.png >/dev/null
after=$(count)
echo "packages: $before before, $after after: $((after - before)) installed by apt-get install ./$(basename "$deb")"
echo "panservo's Installed-Size: $(in_root dpkg-query -W -f='${Installed-Size}' panservo) KiB;" \
  "/usr grew by $(($(du -sm "$root/usr" | cut -f1) - usr_before)) MB"
awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN {
  printf "apt-get install: %.1f s; then the first rendered frame: %.1f s; together %.1f s\n",
    b - a, c - b, c - a }'

# Each command once, from a folder that is no tree of panservo's.
s=/usr/share/panservo
in_root bash -ec "
mkdir -p /tmp/smoke && cd /tmp/smoke
panservo --version
panservo sim --scene $s/scenes/pushed.toml --set sim.duration=2 --trace sim.csv
panservo render --scene $s/scenes/default.toml --duration 0.5 --fps 10 --size 320x180 --out frames --video run.avi
printf '1 where scenes\n' > gui.txt
panservo gui --headless --frames 3 --size 640x360 --script gui.txt --screenshot gui.png | grep 'bundled scene'
panservo sweep --file $s/sweeps/fig4.toml --grid disturbance.force_std=0:40:2 --seeds 1 --set sim.duration=5 --out fig4 --jobs 2 >/dev/null
panservo basin --grid 4x4 --out basin --jobs 2 >/dev/null
panservo certify --samples 500 --grid 8x8 --out certify >/dev/null
panservo check --scene $s/scenes/default.toml --baseline $s/baselines/check-default --report check
panservo vision board --out beacon.pdf
panservo sim --scene $s/scenes/vision.toml --set sim.duration=1 --trace vision.csv
man -w panservo 2>/dev/null || ls /usr/share/man/man1/panservo.1*
ls -l sim.csv run.avi gui.png fig4/*/runs.csv fig4/plot_success_rate.png basin/basin.png \
  certify/map.png beacon.pdf vision.csv
"
# emulate and link on a pseudo-terminal pair made outside (the root has no socat).
socat pty,raw,echo=0,link="$root/tmp/ttyA" pty,raw,echo=0,link="$root/tmp/ttyB" &
socat_pid=$!
for _ in $(seq 100); do [ -e "$root/tmp/ttyB" ] && break; sleep 0.1; done
a=$(readlink "$root/tmp/ttyA") b=$(readlink "$root/tmp/ttyB")
in_root bash -ec "
panservo emulate --port $a > /tmp/emulate.log 2>&1 & emu=\$!
for _ in \$(seq 100); do grep -q ' control' /tmp/emulate.log && break; sleep 0.1; done
panservo link --robot serial:$b@115200 --duration 2 --trace /tmp/link.csv | tail -1
kill -TERM \$emu; wait \$emu; tail -1 /tmp/emulate.log
"
if [ -n "$pydeb" ]; then
  n=$(count)
  in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${rec[@]}" \
    "/tmp/deb/$(basename "$pydeb")" >/dev/null
  echo "python3-panservo: $(($(count) - n)) more packages"
  in_root python3 -c "
import panservo
t = panservo.simulate(panservo.load_scene('$s/scenes/vision.toml'), duration=0.5)
print('import panservo', panservo.__version__, panservo.__file__, ': vision scene', t.rows, 'rows')"
fi
echo "every command ran on the fresh root"
