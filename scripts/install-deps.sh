#!/bin/sh
# Installs the Debian packages indoorfuse needs, calling apt-get only for what is missing.
# Run as root on Debian 12 (the tools' front door: make build / demo / test call it).
#   install-deps.sh           what building, the demo and the tests need
#   install-deps.sh --bench   also libmrpt-dev, for `indoorfuse bench speed`'s MRPT comparison
#                             (about 450 packages: not needed for anything else; make bench-deps)
set -eu

PACKAGES="g++ make cmake libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev \
python3 python3-numpy python3-scipy \
gcc-arm-none-eabi binutils-arm-none-eabi picolibc-arm-none-eabi libstdc++-arm-none-eabi-picolibc \
qemu-system-arm chromium \
libyaml-cpp-dev libmosquitto-dev libsqlite3-dev pkg-config mosquitto mosquitto-clients openssl \
clang libclang-rt-14-dev"
if [ "${1:-}" = "--bench" ]; then
  PACKAGES="$PACKAGES libmrpt-dev"
elif [ -n "${1:-}" ]; then
  echo "install-deps: unknown option $1 (only --bench)" >&2
  exit 2
fi

missing=""
for pkg in $PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $pkg"
  fi
done

# Node.js for the browser tests' driver: any Debian nodejs (18 and later) runs it.
command -v node > /dev/null 2>&1 || missing="$missing nodejs"
command -v npm > /dev/null 2>&1 || missing="$missing npm"

if [ -n "$missing" ]; then
  echo "install-deps: installing:$missing"
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: need root to run apt-get (or install these packages yourself):$missing" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  # shellcheck disable=SC2086
  apt-get install -y -qq --no-install-recommends $missing
fi

# playwright-core (the pinned version in tests/browser/package-lock.json) drives Debian's
# Chromium in the browser tests; it downloads no browser.
here=$(cd "$(dirname "$0")/.." && pwd)
if [ ! -f "$here/tests/browser/node_modules/playwright-core/package.json" ] ||
   ! grep -q "\"version\": \"$(sed -n 's/.*"playwright-core": "\(.*\)".*/\1/p' "$here/tests/browser/package.json")\"" \
     "$here/tests/browser/node_modules/playwright-core/package.json"; then
  echo "install-deps: npm ci in tests/browser (playwright-core)"
  (cd "$here/tests/browser" && npm ci --no-audit --no-fund --loglevel=error)
fi
