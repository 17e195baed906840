#!/usr/bin/env python3
"""The receiver's CPU duty cycle and current from `make device-report` (docs/embedded.md).

    make device-report > report.json && scripts/power-budget.py report.json

Inputs: the engine's instructions per second of the embedded walk (QEMU instruction counts, per
preset), and the current figures below, each with its source. The CPU figures assume one
instruction per cycle at 240 MHz (a lower bound; the table also shows two cycles per
instruction).
"""
import json
import sys

CPU_HZ = 240e6
# ESP32 Series Datasheet v3.5 (Espressif), Table 6 "Power Consumption by Power Modes":
# modem-sleep (CPU on, radio off), 240 MHz, dual-core: 30 mA to 68 mA.
CPU_IDLE_MA, CPU_BUSY_MA = 30.0, 68.0
# ESP-WROOM-32 user manual (Espressif), Table 5: "Wi-Fi / BT Rx and listening" 80 to 90 mA.
RADIO_RX_MA = 85.0
# The seed's scan: interval 40 ms, window 20 ms, back to back (the radio listens half the time).
SCAN_DUTY = 20.0 / 40.0
BATTERY_MAH = 2000.0  # one 18650-class Li-ion cell, derated to 2000 mAh usable
SUPPLY_V = 3.3  # the chip's supply; regulator losses not counted
# The seed's pack: three AA cells, 12.6 Wh, and its objective of under 2 W (seed report, section 2.1).
SEED_PACK_WH, SEED_OBJECTIVE_W = 12.6, 2.0


def main():
    report = json.load(open(sys.argv[1]))
    rows = [("best", report["engine_insn_per_s_best"]), ("seed-pf", report["engine_insn_per_s_seed_pf"]),
            ("seed-kf", report["engine_insn_per_s_seed_kf"])]
    print(f"walk: {report['walk_s']:.1f} s at {report['walk_accel_rate_hz']:.0f} Hz accelerometer, 5000 particles\n")
    print("| preset | engine instructions per s | CPU duty at 240 MHz (1 / 2 cycles per instruction) | "
          "engine's added current | receiver average | power | 2000 mAh cell | the seed's 12.6 Wh pack |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, ips in rows:
        duty1, duty2 = ips / CPU_HZ, 2 * ips / CPU_HZ
        added = duty2 * (CPU_BUSY_MA - CPU_IDLE_MA)  # the pessimistic duty, at the top of the range
        radio = SCAN_DUTY * RADIO_RX_MA + (1 - SCAN_DUTY) * CPU_IDLE_MA
        total = radio + added
        watts = total * 1e-3 * SUPPLY_V
        print(f"| {name} | {ips / 1e6:.2f} M | {100 * duty1:.2f} % / {100 * duty2:.2f} % | {added:.2f} mA | "
              f"{total:.1f} mA | {watts:.2f} W | {BATTERY_MAH / total:.0f} h | {SEED_PACK_WH / watts:.0f} h |")
    print(f"\nscanning alone (radio {100 * SCAN_DUTY:.0f} % of the time at {RADIO_RX_MA:.0f} mA, CPU idle "
          f"{CPU_IDLE_MA:.0f} mA otherwise): {SCAN_DUTY * RADIO_RX_MA + (1 - SCAN_DUTY) * CPU_IDLE_MA:.1f} mA; "
          f"the seed's objective: under {SEED_OBJECTIVE_W:.0f} W, {SEED_PACK_WH / SEED_OBJECTIVE_W:.1f} h on its pack")


if __name__ == "__main__":
    main()
