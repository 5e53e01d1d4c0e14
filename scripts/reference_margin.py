#!/usr/bin/env python3
"""The guidance reference's bank margin against its deploy conditions and its miss distances.

The shipped Mars Smart Lander reference is the scenario's open-loop bank schedule, which flies
full lift up after its 131 deg segment: the guidance can only take range away there. This script
measures the alternative, a reference that ends on a partial bank (lift both ways), on the
shipped scenario and dispersions with only the bank schedule and the overcontrol gain changed:

- the nominal (guided) run: supersonic deploy time after entry, altitude, dynamic pressure;
- a guided campaign of RUNS runs (seed 1): lander miss from that variant's own nominal
  touchdown (median, p90, p99, count within 10 km), deploy altitude p1 / median, the hardest
  touchdown, and bank reversals per run.

Usage (from the repository root, after `cargo build --release`):

    python3 scripts/reference_margin.py [--runs 300] [--canopy target/release/canopy]

Each variant is a copy of the scenario in a temporary directory (with its data tables); nothing
in the repository is changed. Needs pyarrow and numpy. docs/entry-guidance-design.md section 10
quotes its output.
"""

import argparse
import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIO = os.path.join(ROOT, "scenarios", "mars-smart-lander.yaml")
DISPERSIONS = os.path.join(ROOT, "dispersions", "mars-smart-lander.yaml")
MARS_MEAN_RADIUS_M = 3389.5e3  # docs/physics-reference.md#mars-constants

# (label, bank schedule times s, bank deg, overcontrol gain)
VARIANTS = [
    ("shipped: 0-131-0 deg, K 1", [0, 176, 191, 213, 228], [0, 0, 131, 131, 0], 1.0),
    ("0-131-45 deg, K 1", [0, 176, 191, 213, 228], [0, 0, 131, 131, 45], 1.0),
    ("0-131-45 deg, K 2", [0, 176, 191, 213, 228], [0, 0, 131, 131, 45], 2.0),
    ("0-131-45 deg, K 4", [0, 176, 191, 213, 228], [0, 0, 131, 131, 45], 4.0),
    ("0-131-45 deg later (paper's deploy time), K 2", [0, 180, 195, 215, 230], [0, 0, 131, 131, 45], 2.0),
]


def variant_files(workdir, times, banks, gain):
    text = open(SCENARIO).read()
    schedule = "      bank_schedule: {time_s: [%s], bank_deg: [%s]}" % (
        ", ".join("%.1f" % t for t in times),
        ", ".join("%.1f" % b for b in banks),
    )
    text, n1 = re.subn(r"^      bank_schedule: .*$", schedule, text, flags=re.M)
    text, n2 = re.subn(r"^  overcontrol_gain: .*$", "  overcontrol_gain: %s" % gain, text, flags=re.M)
    if n1 != 1 or n2 != 1:
        sys.exit("the scenario's bank_schedule or overcontrol_gain line was not found")
    shutil.copytree(os.path.join(ROOT, "scenarios", "data"), os.path.join(workdir, "data"))
    scenario = os.path.join(workdir, "scenario.yaml")
    open(scenario, "w").write(text)
    disp = re.sub(r"^scenario: .*$", "scenario: scenario.yaml", open(DISPERSIONS).read(), flags=re.M)
    dispersions = os.path.join(workdir, "dispersions.yaml")
    open(dispersions, "w").write(disp)
    return scenario, dispersions


def miss_km(lat_deg, lon_deg, target):
    la, lo = np.radians(lat_deg), np.radians(lon_deg)
    la0, lo0 = math.radians(target[0]), math.radians(target[1])
    a = np.sin((la - la0) / 2) ** 2 + np.cos(la) * math.cos(la0) * np.sin((lo - lo0) / 2) ** 2
    return 2 * MARS_MEAN_RADIUS_M * np.arcsin(np.sqrt(a)) / 1000.0


def measure(canopy, label, times, banks, gain, runs):
    with tempfile.TemporaryDirectory() as work:
        scenario, dispersions = variant_files(work, times, banks, gain)
        nominal = os.path.join(work, "nominal")
        subprocess.run([canopy, "sim", scenario, "--out", nominal, "--history-rate", "0", "--quiet"], check=True)
        s = json.load(open(os.path.join(nominal, "summary.json")))
        entry = next(e["time_s"] for e in s["events"] if e["name"] == "entry_interface")
        dep = s["deploys"]["supersonic_chute"]
        target = (s["touchdown"]["lander"]["latitude_deg"], s["touchdown"]["lander"]["longitude_deg"])
        out = os.path.join(work, "campaign")
        subprocess.run(
            [canopy, "run", "--dispersions", dispersions, "-n", str(runs), "--seed", "1", "--out", out, "--quiet"],
            check=True,
        )
        t = pa.concat_tables([pq.read_table(f) for f in sorted(glob.glob(os.path.join(out, "summary", "*.parquet")))])
        ok = np.array([x == "ok" for x in t.column("status").to_pylist()])
        col = lambda c: t.column(c).to_numpy(zero_copy_only=False)[ok]
        m = miss_km(col("touchdown.lander.latitude_deg"), col("touchdown.lander.longitude_deg"), target)
        alt = col("deploy.supersonic_chute.altitude_m")
        rev = col("guidance.reversals")
        p50, p90, p99 = np.percentile(m, [50, 90, 99])
        print(
            "| %s | %.1f s, %.0f m, %.0f Pa | %d / %d | %.1f / %.1f / %.1f km | %d (%.1f %%) | %.0f / %.0f m | %.2f m/s | %.2f |"
            % (
                label,
                dep["time_s"] - entry,
                dep["altitude_m"],
                dep["dynamic_pressure_pa"],
                ok.sum(),
                t.num_rows,
                p50,
                p90,
                p99,
                (m < 10).sum(),
                100.0 * (m < 10).mean(),
                np.percentile(alt, 1),
                np.median(alt),
                np.nanmax(col("touchdown.lander.speed_mps")),
                rev.mean(),
            ),
            flush=True,
        )


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--canopy", default=os.path.join(ROOT, "target", "release", "canopy"))
    a = ap.parse_args()
    if not os.access(a.canopy, os.X_OK):
        sys.exit("%s: not found; run `cargo build --release` first" % a.canopy)
    print("| reference | nominal supersonic deploy (after entry) | runs ok | miss p50 / p90 / p99 | within 10 km | deploy altitude p1 / median | hardest touchdown | reversals per run |")
    print("|---|---|---|---|---|---|---|---|")
    for label, times, banks, gain in VARIANTS:
        measure(a.canopy, label, times, banks, gain, a.runs)


if __name__ == "__main__":
    main()
