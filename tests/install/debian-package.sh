#!/usr/bin/env bash
# The Debian package (cpack -G DEB): built from this build, its dependencies satisfiable on this
# Debian (dpkg --dry-run), its files where Debian has them, stripped, and the program unpacked
# into a fresh root and run from / with nothing of the source or build tree.
#   debian-package.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
tmp=$(mktemp -d /tmp/idog-deb.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
(cd "$build" && cpack -G DEB -B "$tmp/out" > "$tmp/cpack.log" 2>&1) || fail "cpack: $(cat "$tmp/cpack.log")"
deb=$(ls "$tmp"/out/idog_*_amd64.deb)
dpkg-deb -I "$deb" > "$tmp/info"
for dep in libespeak-ng1 libopencv-core406 libopencv-imgproc406 libasound2 libsndfile1 libevdev2 \
           liblcm1 libsodium23 libtomlplusplus3 espeak-ng-data; do
  grep "^ Depends:" "$tmp/info" | grep -q "$dep" || fail "Depends lacks $dep: $(grep Depends "$tmp/info")"
done
# Everything it depends on is a package this Debian has (here: installed).
dpkg --dry-run -i "$deb" > "$tmp/dry.log" 2>&1 || fail "dpkg --dry-run -i: $(cat "$tmp/dry.log")"
dpkg-deb -c "$deb" | awk '{print $6}' > "$tmp/files"
for f in ./usr/bin/idog ./usr/lib/systemd/system/idog.service ./usr/lib/systemd/system/idog-daemon@.service \
         ./usr/share/idog/config/idog.toml ./usr/share/idog/config/real-robot.example.toml \
         ./usr/share/idog/config/scenarios/straight_offset.toml ./usr/share/idog/sounds/fault.wav \
         ./usr/share/doc/idog/LICENSE; do
  grep -qx "$f" "$tmp/files" || fail "the package has no $f"
done
root=$tmp/root
dpkg-deb -x "$deb" "$root"
readelf -S "$root/usr/bin/idog" | grep -q "\.debug_info" && fail "/usr/bin/idog is not stripped"
grep -q "^ExecStart=/usr/bin/idog run --config /etc/idog/idog.toml\$" "$root/usr/lib/systemd/system/idog.service" ||
  fail "the unit runs: $(grep ExecStart= "$root/usr/lib/systemd/system/idog.service")"
# Run from /, as installed: its data from its own place.
unset IDOG_DATA_DIR XDG_CONFIG_HOME XDG_STATE_HOME STATE_DIRECTORY
export HOME=$tmp/home
mkdir -p "$HOME"
cd /
idog=$root/usr/bin/idog
"$idog" --version | grep -q "^idog " || fail "--version"
"$idog" config check "$root/usr/share/idog/config/idog.toml" > "$tmp/check.out" 2>&1 ||
  fail "config check: $(cat "$tmp/check.out")"
"$idog" selftest > "$tmp/selftest.out" 2> "$tmp/selftest.err" || true
grep -q "^idog: config $root/usr/share/idog/config/idog.toml\$" "$tmp/selftest.err" ||
  fail "selftest took: $(cat "$tmp/selftest.err")"
for check in config camera lidar base vision "closed loop"; do
  grep -q "^  ok   $check" "$tmp/selftest.out" || fail "selftest $check: $(cat "$tmp/selftest.out")"
done
"$idog" run --duration 3 > /dev/null 2> "$tmp/run.err" || fail "idog run: $(cat "$tmp/run.err")"
grep -q "idle -> guiding" "$tmp/run.err" || fail "run never guided: $(cat "$tmp/run.err")"
echo "the Debian package installs, depends on what it links, and runs from /: $(du -h "$deb" | cut -f1)"
