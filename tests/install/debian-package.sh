#!/usr/bin/env bash
# The Debian package (cpack -G DEB): built from this build, its dependencies satisfiable on this
# Debian (dpkg --dry-run), its files where Debian has them, stripped, its debug symbols in
# idog-dbgsym, /etc/idog/idog.toml a conffile; unpacked into a fresh root and run from / with
# nothing of the source or build tree; then in a chroot of its own that holds only the package's
# files and what its Depends provide (the libraries it links, espeak-ng's data), as a machine
# that installed the .deb has them.
#   debian-package.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
tmp=$(mktemp -d /tmp/idog-deb.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
(cd "$build" && cpack -G DEB -B "$tmp/out" > "$tmp/cpack.log" 2>&1) || fail "cpack: $(cat "$tmp/cpack.log")"
deb=$(ls "$tmp"/out/idog_*_amd64.deb)
ddeb=$(ls "$tmp"/out/idog-dbgsym_*_amd64.ddeb) || fail "no debug-symbols package: $(ls "$tmp/out")"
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
         ./usr/share/doc/idog/LICENSE ./usr/share/idog/lang/es.toml ./usr/share/idog/lang/de.toml \
         ./usr/share/idog/lang/en.toml ./etc/idog/idog.toml; do
  grep -qx "$f" "$tmp/files" || fail "the package has no $f"
done
root=$tmp/root
dpkg-deb -x "$deb" "$root"
readelf -S "$root/usr/bin/idog" | grep -q "\.debug_info" && fail "/usr/bin/idog is not stripped"
dpkg-deb -e "$deb" "$tmp/control"
grep -qx "/etc/idog/idog.toml" "$tmp/control/conffiles" || fail "/etc/idog/idog.toml is no conffile"
# The debug symbols: idog-dbgsym for this version, the program's by its build id.
dpkg-deb -I "$ddeb" > "$tmp/dinfo"
version=$(dpkg-deb -f "$deb" Version)
grep -q "^ Depends: idog (= $version)" "$tmp/dinfo" || fail "idog-dbgsym: $(cat "$tmp/dinfo")"
id=$(readelf -n "$root/usr/bin/idog" | awk '/Build ID/ {print $3}')
dpkg-deb -x "$ddeb" "$tmp/dbg"
debug=$tmp/dbg/usr/lib/debug/.build-id/${id:0:2}/${id:2}.debug
readelf -S "$debug" 2> /dev/null | grep -q "\.debug_info" || fail "no debug symbols for build id $id in idog-dbgsym"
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

# A root of its own: the package, and of the system only what its Depends bring.
if [ "$(id -u)" != 0 ] || ! command -v unshare > /dev/null; then
  echo "the Debian package installs, depends on what it links, and runs from /: $(du -h "$deb" | cut -f1)"
  echo "(the chroot needs root and unshare: not run)"
  exit 0
fi
jail=$tmp/jail
dpkg-deb -x "$deb" "$jail"
for lib in $(ldd "$jail/usr/bin/idog" "$jail"/usr/lib/idog/*.so | awk '/=>/ {print $3} /ld-linux/ {print $1}' | sort -u); do
  mkdir -p "$jail$(dirname "$lib")"
  cp -L "$lib" "$jail$lib"
done
for pkg in espeak-ng-data; do
  dpkg -L "$pkg" | while read -r f; do
    if [ -f "$f" ]; then mkdir -p "$jail$(dirname "$f")"; cp -a "$f" "$jail$f"; fi
  done
done
mkdir -p "$jail/proc" "$jail/dev" "$jail/tmp" "$jail/root"
mknod -m 666 "$jail/dev/null" c 1 3
chroot_bin=$(command -v chroot)
in_jail() { unshare --mount --pid --fork --mount-proc="$jail/proc" env -i HOME=/root PATH=/usr/bin "$chroot_bin" "$jail" "$@"; }
in_jail /usr/bin/idog config check /etc/idog/idog.toml > "$tmp/jail-check.out" 2>&1 ||
  fail "chroot: config check /etc/idog/idog.toml: $(cat "$tmp/jail-check.out")"
in_jail /usr/bin/idog selftest > "$tmp/jail-selftest.out" 2>&1 || true
for check in config camera lidar base vision "closed loop"; do
  grep -q "^  ok   $check" "$tmp/jail-selftest.out" || fail "chroot: selftest $check: $(cat "$tmp/jail-selftest.out")"
done
grep -q "^idog: config /etc/idog/idog.toml\$" "$tmp/jail-selftest.out" || fail "chroot: selftest took $(cat "$tmp/jail-selftest.out")"
in_jail /usr/bin/idog run --duration 5 > "$tmp/jail-run.out" 2>&1 || fail "chroot: idog run: $(cat "$tmp/jail-run.out")"
grep -q "idle -> guiding" "$tmp/jail-run.out" || fail "chroot: run never guided: $(cat "$tmp/jail-run.out")"
if [ -e "$jail/usr/share/idog/maps/freiburg-079.yaml" ]; then
  in_jail /usr/bin/idog sim --scenario /usr/share/idog/config/scenarios/freiburg_corridor.toml --json \
    > "$tmp/jail-sim.json" 2> "$tmp/jail-sim.err" || fail "chroot: sim: $(cat "$tmp/jail-sim.err")"
  grep -q '"reached_goal":true' "$tmp/jail-sim.json" || fail "chroot: sim on a floor plan: $(cat "$tmp/jail-sim.json")"
fi
# In Spanish, as a user's own config: every sentence from the installed catalogue, the voice es.
mkdir -p "$jail/root/.config/idog"
printf '[audio]\nlanguage = "es"\nsink = "wav:/root/dicho.wav"\n[guide]\nautostart = true\n[view]\nlisten = ""\n' \
  > "$jail/root/.config/idog/idog.toml"
in_jail /usr/bin/idog config check /root/.config/idog/idog.toml > "$tmp/jail-es.out" 2>&1 ||
  fail "chroot: the Spanish config: $(cat "$tmp/jail-es.out")"
grep -q "speaking es" "$tmp/jail-es.out" || fail "chroot: $(cat "$tmp/jail-es.out")"
in_jail /usr/bin/idog run --duration 4 > "$tmp/jail-es-run.out" 2>&1 || fail "chroot: Spanish run: $(cat "$tmp/jail-es-run.out")"
test "$(stat -c %s "$jail/root/dicho.wav")" -gt 100000 || fail "chroot: the Spanish run said nothing"
echo "the Debian package installs, depends on what it links, and runs from / and in a root of its own" \
     "($(du -sh "$jail" | cut -f1)): $(du -h "$deb" | cut -f1), debug symbols $(du -h "$ddeb" | cut -f1)"
