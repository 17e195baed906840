#!/bin/bash
# Instructions per particle per step of the particle filter on this machine's build (x86-64,
# portable unless configured otherwise), counted by callgrind: deterministic, unlike times on a
# shared VM. Runs build/bin/indoorfuse_pf_steps with 20 and 60 steps and divides the difference
# by 40 steps x 5000 particles, so set-up cancels. Needs valgrind (Debian package valgrind).
#
#   scripts/pf-instructions.sh [build/bin/indoorfuse_pf_steps]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin/indoorfuse_pf_steps}
[ -x "$bin" ] || { echo "pf-instructions: $bin not built (cmake --build --preset release)" >&2; exit 2; }
command -v valgrind > /dev/null || { echo "pf-instructions: valgrind not installed" >&2; exit 2; }
count() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$@" 2>&1 >/dev/null |
      sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
per_particle() {  # mode beacons
  local a b
  a=$(count "$1" 20 "$2")
  b=$(count "$1" 60 "$2")
  python3 -c "print(f'{($b - $a) / 40 / 5000:.1f}')"
}
loose=$(per_particle loose 3)
best=$(per_particle best 3)
best11=$(per_particle best 11)
per_beacon=$(python3 -c "print(f'{($best11 - $best) / 8:.1f}')")
echo "loose step (seed preset)          $loose instructions per particle"
echo "best's tight step, 3 beacons       $best instructions per particle"
echo "best's tight step, 11 beacons      $best11 instructions per particle"
echo "each extra beacon                  $per_beacon instructions per particle"
