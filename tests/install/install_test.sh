#!/usr/bin/env bash
# cmake --install puts the binaries, the unit, the sysusers entry, the udev
# rules, the sysctl snippet and the configurations in their places, the
# installed daemon accepts the installed configurations (the simulated and
# the example real cell), and systemd-analyze verify passes on the
# installed unit where systemd-analyze exists.
#
#   install_test.sh BUILD_DIR
set -euo pipefail
build=$1
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
DESTDIR="$root" cmake --install "$build" > /dev/null
prefix=$(grep -m1 '^CMAKE_INSTALL_PREFIX:' "$build/CMakeCache.txt" | cut -d= -f2)
dest="$root$prefix"
for f in sbin/binlightd bin/binlight bin/binlight-robot-sim lib/systemd/system/binlightd.service \
         lib/sysusers.d/binlight.conf etc/binlight/sim-cell.toml etc/binlight/scenes/default.toml \
         etc/binlight/parts/pin.toml etc/binlight/grippers/suction_10.toml etc/binlight/example-cell.toml \
         etc/binlight/calibration/example-rig.toml lib/udev/rules.d/70-binlight.rules \
         lib/sysctl.d/60-binlight-gige.conf; do
  [ -e "$dest/$f" ] || { echo "install_test: $prefix/$f was not installed" >&2; exit 1; }
done
"$dest/sbin/binlightd" --config "$dest/etc/binlight/sim-cell.toml" --check
"$dest/sbin/binlightd" --config "$dest/etc/binlight/example-cell.toml" --check
# The sysctl snippet is key = value lines only.
if grep -vE '^(#.*|$|net\.core\.[a-z_]+ = [0-9]+)$' "$dest/lib/sysctl.d/60-binlight-gige.conf"; then
  echo "install_test: 60-binlight-gige.conf has lines sysctl would not read" >&2
  exit 1
fi
if command -v systemd-analyze > /dev/null; then
  # The unit names its paths under the prefix; verify it where they are now.
  sed "s#$prefix/#$dest/#g" "$dest/lib/systemd/system/binlightd.service" > "$root/binlightd.service"
  systemd-analyze verify "$root/binlightd.service"
  echo "install_test: systemd-analyze verify passed"
else
  echo "install_test: systemd-analyze not installed, unit not verified"
fi
