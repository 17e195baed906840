#!/bin/sh
# Rewrites the demo and device gate baselines (docs/demo-gate.json, docs/device-gate.json) from
# this tree's figures. Run after `make build mcu-qemu`; a figure made worse is a decision named in
# the commit and in docs/accuracy-changes.md.
set -eu
cd "$(dirname "$0")/.."
cli=${INDOORFUSE_CLI:-build/bin/indoorfuse}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$cli" demo --json > "$tmp/demo.json"
python3 tests/gates/check_gate.py baseline-demo "$tmp/demo.json" docs/demo-gate.json
scripts/device-report.sh build-qemu/bin/indoorfuse_device_tests.elf > "$tmp/device.json"
python3 tests/gates/check_gate.py baseline-device "$tmp/device.json" docs/device-gate.json
echo "docs/demo-gate.json, docs/device-gate.json rewritten"
