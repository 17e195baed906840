#!/usr/bin/env python3
"""Gates the demo's figures and the device budgets against committed baselines.

    check_gate.py demo   BASELINE.json DEMO.json      (DEMO: `indoorfuse demo --json`)
    check_gate.py device BASELINE.json REPORT.json    (REPORT: `make device-report`)

A baseline is {"slack": 0.05, "figures": {NAME: {"value": V, "better": "lower"|"higher"}}}.
Fails (exit 1, each reason printed) when a figure is missing from the current run or worse than
its baseline by more than the slack (relative). Better figures pass and are listed, so that a
commit can lower the baseline with `scripts/update-gates.sh`; a baseline raised (made worse) is
a decision named in docs/accuracy-changes.md.
"""
import json
import sys

# The demo: `best` and the seed's PF preset on every scenario (mean and p75 error).
DEMO_METHODS = ("best", "seed-pf")
DEMO_STATS = ("mean_m", "p75_m")
# The device: what an embedded user budgets for the engine (not the test image's own flash and
# RAM, which follow its checks; the host/device track agreement has its own 5 cm check in the
# image). Lower is better for all of them.
DEVICE_FIGURES = ("localizer_bytes", "pf_bytes_per_particle", "stack_bytes", "pf_insn_per_particle",
                  "pf_best_insn_per_particle", "pf_best_drifted_insn_per_particle",
                  "engine_insn_per_s_best", "engine_insn_per_s_seed_pf", "engine_insn_per_s_seed_kf")


def demo_figures(run):
    out = {}
    for scenario, methods in run.items():
        for m in DEMO_METHODS:
            for s in DEMO_STATS:
                if m in methods and s in methods[m]:
                    out[f"{scenario}/{m}/{s}"] = methods[m][s]
    return out


def device_figures(report):
    return {k: report[k] for k in DEVICE_FIGURES if k in report}


def check(baseline, current):
    """Returns (failures, improvements) as lists of lines."""
    slack = baseline.get("slack", 0.05)
    failures, better = [], []
    for name, want in sorted(baseline["figures"].items()):
        if name not in current:
            failures.append(f"{name}: missing from this run (baseline {want['value']})")
            continue
        got, ref = current[name], want["value"]
        lower = want.get("better", "lower") == "lower"
        if not isinstance(got, (int, float)) or got != got:
            failures.append(f"{name}: not a number ({got!r})")
            continue
        worse = got > ref * (1 + slack) + 1e-12 if lower else got < ref * (1 - slack) - 1e-12
        if worse:
            failures.append(f"{name}: {got:.6g} is worse than the baseline {ref:.6g} by more than {100 * slack:.0f} %")
        elif (got < ref) if lower else (got > ref):
            better.append(f"{name}: {got:.6g} (baseline {ref:.6g})")
    return failures, better


def baseline_of(current, slack=0.05):
    return {"slack": slack, "figures": {k: {"value": v, "better": "lower"} for k, v in sorted(current.items())}}


def main(argv):
    if len(argv) < 4 or argv[1] not in ("demo", "device", "baseline-demo", "baseline-device"):
        print(__doc__)
        return 2
    kind = argv[1]
    if kind.startswith("baseline-"):
        current = json.load(open(argv[2]))
        figures = demo_figures(current) if kind == "baseline-demo" else device_figures(current)
        with open(argv[3], "w") as f:
            json.dump(baseline_of(figures), f, indent=2, sort_keys=True)
            f.write("\n")
        return 0
    baseline = json.load(open(argv[2]))
    current = json.load(open(argv[3]))
    figures = demo_figures(current) if kind == "demo" else device_figures(current)
    failures, better = check(baseline, figures)
    for line in better:
        print(f"better than the baseline: {line}")
    for line in failures:
        print(f"GATE FAILED: {line}", file=sys.stderr)
    print(f"{kind} gate: {len(baseline['figures'])} figures, {len(failures)} failed, {len(better)} better")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
