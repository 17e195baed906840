#!/usr/bin/env python3
"""The size of each way the simulator disagrees with the engine (docs/simulation.md).

For a scenario, runs `indoorfuse demo` on the scenario as shipped (every effect on), with each
effect turned off alone, with all of them off (the engine's own models: the mirror the
simulator must not be), and with a pocket carry; prints the mean error of `best`, `seed-kf`,
`seed-pf`, `pdr` and the seed's unfiltered `lsq` over the runs (errors pooled over the whole walk) as a Markdown table.

    python3 scripts/sim-effects.py [--scenario fc132] [--runs 24] [--seed 1001]
        [--bin build/bin/indoorfuse] [--scenario-dir scenarios]

Seeds 2001 and on are scored seeds: no engine default was chosen on them (docs/decisions/).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

# Each effect: its name in the table and the scenario overrides that turn it off.
EFFECTS = [
    ("step swing not from Weinberg", {"walker": {"step_model_noise": 0}}),
    ("cadence jitter", {"walker": {"cadence_sd": 0}}),
    ("gait harmonic", {"walker": {"gait_harmonic": 0}}),
    ("device tilt and its sway", {"imu": {"device_pitch_deg": 0, "device_roll_deg": 0, "tilt_sway_deg": 0}}),
    ("quaternion tilt error", {"imu": {"quat_tilt_error_deg": 0}}),
    ("heading wander", {"imu": {"yaw_wander_deg": 0}}),
    ("two-slope path loss", {"radio": {"far_exponent_extra": 0}}),
    ("obstructed (NLOS) patches", {"radio": {"nlos_fraction": 0}}),
    ("Rician multipath fading", {"radio": {"rician_k_db": 40}}),
    ("receiver gain offset", {"radio": {"receiver_offset_db": 0}}),
    ("sweep in another room, body in the way", {"calibration": {"exponent_sd": 0, "body_loss_share": 0}}),
    ("beacon survey error", {"engine_position_error_m": 0}),
]
METHODS = ["best", "seed-kf", "seed-pf", "pdr", "lsq"]


def merge(base, overrides):
    out = dict(base)
    for key, value in overrides.items():
        if isinstance(value, dict):
            section = dict(out.get(key, {}))
            section.update(value)
            out[key] = section
        else:
            out[key] = value
    return out


def run(binary, scenario, runs, seed, workdir, name):
    path = os.path.join(workdir, name + ".json")
    with open(path, "w") as f:
        json.dump(scenario, f)
    out = subprocess.run([binary, "demo", "--json", "--runs", str(runs), "--seed", str(seed), "--scenario", path],
                         check=True, capture_output=True, text=True).stdout
    result = json.loads(out)
    (scen,) = result.values()
    return {m: scen[m]["mean_m"] for m in METHODS}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="fc132")
    ap.add_argument("--runs", type=int, default=24)
    ap.add_argument("--seed", type=int, default=2001)
    ap.add_argument("--bin", default="build/bin/indoorfuse")
    ap.add_argument("--scenario-dir", default="scenarios")
    args = ap.parse_args()
    with open(os.path.join(args.scenario_dir, args.scenario + ".json")) as f:
        base = json.load(f)
    all_off = base
    for _, overrides in EFFECTS:
        all_off = merge(all_off, overrides)
    rows = [("as shipped (every effect on)", base)]
    rows += [("without " + name, merge(base, overrides)) for name, overrides in EFFECTS]
    rows += [("every effect off (the engine's own models)", all_off),
             ("pocket carry instead of hand", merge(base, {"imu": {"carry": "pocket", "device_pitch_deg": 60,
                                                                   "tilt_sway_deg": 20}}))]
    print(f"{args.scenario}, seeds {args.seed}..{args.seed + args.runs - 1}, mean error (m) over the whole walk\n")
    print("| variant | " + " | ".join(f"`{m}`" for m in METHODS) + " |")
    print("| --- |" + " --- |" * len(METHODS))
    with tempfile.TemporaryDirectory() as workdir:
        for k, (name, scenario) in enumerate(rows):
            means = run(args.bin, scenario, args.runs, args.seed, workdir, f"v{k}")
            print(f"| {name} | " + " | ".join(f"{means[m]:.2f}" for m in METHODS) + " |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
