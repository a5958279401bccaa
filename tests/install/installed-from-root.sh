#!/usr/bin/env bash
# The installed program as a caregiver runs it: installed to a fresh prefix, started from /, with
# no source tree to lean on. It finds its shipped config, earcons and scenarios from its own
# place; a user's ~/.config/idog/idog.toml is taken before the shipped one, and the paths it
# writes are from its own folder.
#   installed-from-root.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
tmp=$(mktemp -d /tmp/idog-install.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
idog=$prefix/bin/idog
share=$prefix/share/idog
unset IDOG_DATA_DIR XDG_CONFIG_HOME XDG_STATE_HOME STATE_DIRECTORY
export HOME=$tmp/home
mkdir -p "$HOME"
cd /
fail() { echo "FAIL: $*" >&2; exit 1; }

# The shipped default's check, from /.
"$idog" config check "$share/config/idog.toml" > "$tmp/check.out" 2>&1 ||
  fail "config check of the installed default: $(cat "$tmp/check.out")"
"$idog" config check "$share/config/real-robot.example.toml" > "$tmp/check2.out" 2>&1 ||
  fail "config check of the installed example: $(cat "$tmp/check2.out")"

# The system config for this prefix (PREFIX/etc/idog; /etc/idog for a package's /usr).
"$idog" config check "$prefix/etc/idog/idog.toml" > "$tmp/check-etc.out" 2>&1 ||
  fail "config check of the installed system config: $(cat "$tmp/check-etc.out")"
# Every language installed with its sentences.
for l in es de; do
  printf '[audio]\nlanguage = "%s"\n' "$l" > "$tmp/$l.toml"
  "$idog" config check "$tmp/$l.toml" > "$tmp/check-$l.out" 2>&1 || fail "language $l: $(cat "$tmp/check-$l.out")"
  grep -q "speaking $l" "$tmp/check-$l.out" || fail "language $l: $(cat "$tmp/check-$l.out")"
  grep -q "note:" "$tmp/check-$l.out" && fail "language $l leaves something out: $(cat "$tmp/check-$l.out")"
done

# A new language begun from the template: what it leaves out is named, and said in English.
printf 'ready = "iDog est prêt."\nguiding = "Je guide."\n' > "$share/lang/fr.toml"
printf '[audio]\nlanguage = "fr"\n' > "$tmp/fr.toml"
"$idog" config check "$tmp/fr.toml" > "$tmp/check-fr.out" 2>&1 || fail "language fr: $(cat "$tmp/check-fr.out")"
n=$(grep -c "^[a-z_]* = " "$share/lang/en.toml")
grep -q "note: the \"fr\" sentences leave out $((n - 2)) messages, said in English: paused, " "$tmp/check-fr.out" ||
  fail "the French left out, said as: $(cat "$tmp/check-fr.out")"
printf 'redy = "Prêt."\n' >> "$share/lang/fr.toml"
if "$idog" config check "$tmp/fr.toml" > "$tmp/check-fr2.out" 2>&1; then fail "a misspelt message name passed"; fi
grep -q "fr.toml:3: 'redy' is not a message name" "$tmp/check-fr2.out" || fail "misspelt: $(cat "$tmp/check-fr2.out")"
rm "$share/lang/fr.toml"

# idog run with no config named: the shipped default, its scenario and earcons found.
"$idog" run --duration 5 > "$tmp/run.out" 2> "$tmp/run.err" || fail "idog run: $(cat "$tmp/run.err")"
grep -q "^idog: config $share/config/idog.toml\$" "$tmp/run.err" || fail "run took: $(head -1 "$tmp/run.err")"
grep -q "idle -> guiding" "$tmp/run.err" || fail "run never guided: $(cat "$tmp/run.err")"
if grep -i "cannot open\|cannot read\|no such file\|not found\|missing\|no earcons" "$tmp/run.err" |
   grep -v "ALSA cannot open 'default'" | grep -q . ; then
  fail "run could not find something: $(cat "$tmp/run.err")"
fi
# No sound card here: the speech went to the state folder, not the folder it started in (/).
if grep -q "speech goes to" "$tmp/run.err"; then
  test -s "$HOME/.local/state/idog/idog-speech.wav" || fail "no speech WAV in ~/.local/state/idog"
  test ! -e /out/idog-speech.wav || fail "speech written under /out"
fi

# The self-test, from /: the config and the closed loop in the simulated world.
"$idog" selftest > "$tmp/selftest.out" 2>&1 || true
for check in config camera lidar base vision "closed loop"; do
  grep -q "^  ok   $check" "$tmp/selftest.out" || fail "selftest $check: $(cat "$tmp/selftest.out")"
done

# A scenario on a real building's floor plan, installed with its plan.
if [ -e "$share/maps/freiburg-079.yaml" ]; then
  "$idog" sim --scenario "$share/config/scenarios/freiburg_corridor.toml" --json > "$tmp/sim.json" ||
    fail "sim on the installed floor plan: $(cat "$tmp/sim.json")"
  grep -q '"reached_goal":true' "$tmp/sim.json" || fail "floor-plan scenario: $(cat "$tmp/sim.json")"
fi

# A user's own config, found before the shipped one; its relative paths from its own folder.
mine=$HOME/.config/idog
mkdir -p "$mine/scenarios"
cp "$share/config/scenarios/straight_offset.toml" "$mine/scenarios/mine.toml"
cat > "$mine/idog.toml" <<'TOML'
[audio]
sink = "wav:said/speech.wav"
[guide]
autostart = true
[sim]
scenario = "scenarios/mine.toml"
[view]
listen = ""
TOML
"$idog" config check "$mine/idog.toml" > "$tmp/check3.out" 2>&1 ||
  fail "config check of the user's config: $(cat "$tmp/check3.out")"
"$idog" run --duration 3 > "$tmp/run2.out" 2> "$tmp/run2.err" || fail "idog run (user): $(cat "$tmp/run2.err")"
grep -q "^idog: config $mine/idog.toml\$" "$tmp/run2.err" || fail "user run took: $(head -1 "$tmp/run2.err")"
test -s "$mine/said/speech.wav" || fail "the user's relative WAV was not written beside their config"
# A scenario the config names that is not there is said with the path it was looked for at.
sed -i 's|scenarios/mine.toml|scenarios/gone.toml|' "$mine/idog.toml"
if "$idog" config check "$mine/idog.toml" > "$tmp/check4.out" 2>&1; then
  fail "a missing scenario passed the check"
fi
grep -q "$mine/scenarios/gone.toml" "$tmp/check4.out" || fail "missing scenario said as: $(cat "$tmp/check4.out")"
# The systemd units, made for this prefix: systemd-analyze finds every command they run.
if command -v systemd-analyze > /dev/null; then
  units=$prefix/lib/systemd/system
  test -e "$units/idog.service" || fail "no unit in $units"
  cp "$units/idog-daemon@.service" "$tmp/idog-daemon@robot.service"
  for unit in "$units/idog.service" "$tmp/idog-daemon@robot.service"; do
    systemd-analyze verify "$unit" > "$tmp/verify.out" 2>&1 ||
      fail "systemd-analyze verify $unit: $(cat "$tmp/verify.out")"
  done
  grep -q "^ExecStart=$prefix/bin/idog run --config /etc/idog/idog.toml\$" "$units/idog.service" ||
    fail "the unit runs: $(grep ExecStart= "$units/idog.service")"
fi
echo "installed iDog runs from /: config check, run, selftest, sim on a floor plan, a user's config, its units"
