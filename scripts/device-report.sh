#!/bin/sh
# Runs the Cortex-M4F test image under QEMU and prints its budgets as one JSON object:
# flash and RAM from arm-none-eabi-size, the rest from the image's `device-report` line.
set -eu
image="$1"
out=$(qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -icount shift=0 -kernel "$image" 2>&1) || {
  echo "device-report: the image failed:" >&2; echo "$out" >&2; exit 1; }
report=$(echo "$out" | sed -n 's/^device-report //p')
sizes=$(arm-none-eabi-size -A "$image")
flash=$(echo "$sizes" | awk '/^\.(text|rodata|init|fini|ARM|preinit_array|init_array|fini_array|data|tdata)/ {s += $2} END {print s}')
ram=$(echo "$sizes" | awk '/^\.(data|tdata|bss|tbss|noinit)/ {s += $2} END {print s}')
echo "$report" | /usr/bin/python3 -c "
import json, sys
r = json.load(sys.stdin)
r['flash_bytes'] = int(sys.argv[1]); r['ram_bytes'] = int(sys.argv[2])
print(json.dumps(r, indent=2, sort_keys=True))" "$flash" "$ram"
