"""Independent check of a campaign's Parquet summary with pyarrow (not canopy's own reader).

Usage: python3 tests/python/check_summary.py CAMPAIGN_DIR N
Checks the row count, run ids, the required column families and their units, the provenance
metadata, and that every run succeeded. Prints "python: 1 passed, 0 failed" or raises.
"""

import glob
import json
import os
import sys

import pyarrow.parquet as pq


# README "Summary units": unit suffixes of scenario field names, longest first
UNIT_SUFFIXES = [
    ("_n_s_per_m", "N s/m"), ("_n_per_m", "N/m"), ("_kg_m2", "kg m^2"), ("_jpkgk", "J/(kg K)"),
    ("_kgpm3", "kg/m^3"), ("_per_s", "1/s"), ("_radps", "rad/s"), ("_mps2", "m/s^2"),
    ("_dps", "deg/s"), ("_mps", "m/s"), ("_deg", "deg"), ("_rad", "rad"), ("_m2", "m^2"),
    ("_km", "km"), ("_kg", "kg"), ("_pa", "Pa"), ("_nm", "N m"), ("_hz", "Hz"), ("_k", "K"),
    ("_n", "N"), ("_m", "m"), ("_s", "s"),
]


def unit_of(path: str):
    last = path.rsplit(".", 1)[-1].split("@")[0].split("[")[0]
    for suffix, unit in UNIT_SUFFIXES:
        if len(last) > len(suffix) and last.endswith(suffix):
            return unit
    return None


def main(campaign_dir: str, n: int) -> None:
    parts = sorted(glob.glob(os.path.join(campaign_dir, "summary", "part-*.parquet")))
    assert parts, "no part files"
    table = pq.read_table(os.path.join(campaign_dir, "summary"))
    assert table.num_rows == n, f"{table.num_rows} rows, expected {n}"
    ids = sorted(table.column("run_id").to_pylist())
    assert ids == list(range(n)), "run ids are not 0..N-1 exactly once"
    names = table.schema.names
    for prefix in ("run_id", "status", "error", "in.", "line.", "deploy.", "recontact.", "touchdown."):
        assert any(c.startswith(prefix) for c in names), f"no column starting with {prefix}"
    for c in names:
        if c.startswith("line.") and c.endswith("_n"):
            field = table.schema.field(c)
            assert field.metadata and field.metadata.get(b"unit") == b"N", f"{c} lacks unit N"
    # every in.* column carries its unit: the unit of its path's suffix (README, Summary units),
    # or 1 for a scale factor (apply: scale, as the manifest lists each input) and for a path
    # with no unit suffix; event-trigger thresholds take their quantity's unit
    manifest = json.load(open(os.path.join(campaign_dir, "manifest.json")))
    applied = {i["column"]: i for i in manifest["dispersed_inputs"]}
    inputs = [c for c in names if c.startswith("in.")]
    assert inputs and sorted(inputs) == sorted(applied), "manifest.dispersed_inputs differs from the in.* columns"
    for c in inputs:
        field = table.schema.field(c)
        unit = (field.metadata or {}).get(b"unit", b"").decode()
        assert unit, f"{c} has no unit"
        assert unit == applied[c]["unit"], f"{c}: unit {unit!r}, manifest says {applied[c]['unit']!r}"
        path = applied[c]["path"]
        if applied[c]["apply"] == "scale":
            assert unit == "1", f"{c} is a scale factor but has unit {unit!r}"
        elif path.rsplit(".", 2)[-2:][0] == "trigger":
            pass  # the unit of the trigger's quantity, checked by the Rust tests
        else:
            expect = unit_of(path)
            assert unit == (expect or "1"), f"{c}: unit {unit!r}, its suffix says {expect!r}"
    checked_units = len(inputs)
    # provenance where Arrow readers look (the schema) as well as in the Parquet key-value metadata
    schema_meta = table.schema.metadata or {}
    for key in (b"canopy.seed", b"canopy.scenario_sha256", b"canopy.scenario_inputs_sha256", b"canopy.build", b"canopy.schema_version"):
        assert key in schema_meta, f"no {key!r} in read_table().schema.metadata"
    assert set(table.column("status").to_pylist()) == {"ok"}, "a smoke run failed"
    peaks = [v for c in names if c.endswith(".peak_n") for v in table.column(c).to_pylist()]
    assert all(v is not None and v >= 0.0 for v in peaks), "missing or negative peak load"
    meta = pq.read_metadata(parts[0]).metadata
    for key in (b"canopy.seed", b"canopy.scenario_sha256", b"canopy.version", b"canopy.schema_version"):
        assert key in meta, f"no {key!r} in key-value metadata"
    assert str(manifest["seed"]).encode() == meta[b"canopy.seed"]
    # the scenario's input closure, recomputed here from the files: one "<sha256>  <path>" line
    # per file (the scenario, then its tables sorted by path), hashed as a whole
    import hashlib
    scenario = manifest["scenario_file"]
    folder = os.path.dirname(scenario)
    listing = ""
    for i, f in enumerate(manifest["scenario_inputs"]):
        path = scenario if i == 0 else os.path.join(folder, f["path"])
        digest = hashlib.sha256(open(path, "rb").read()).hexdigest()
        assert digest == f["sha256"], f"{path}: SHA-256 differs from the manifest"
        # the campaign directory's own copy, which check, replay and report read
        stored = os.path.join(sys.argv[1], f["stored"])
        assert hashlib.sha256(open(stored, "rb").read()).hexdigest() == f["sha256"], f"{stored}: the stored copy differs"
        listing += f"{digest}  {f['path']}\n"
    assert [f["path"] for f in manifest["scenario_inputs"][1:]] == sorted(f["path"] for f in manifest["scenario_inputs"][1:])
    assert meta[b"canopy.scenario_inputs"] == listing.encode(), "input listing differs"
    closure = hashlib.sha256(listing.encode()).hexdigest()
    assert meta[b"canopy.scenario_inputs_sha256"] == closure.encode() == manifest["scenario_inputs_sha256"].encode()
    assert meta[b"canopy.build"].startswith(b"0.1.0+src."), meta[b"canopy.build"]
    assert meta[b"canopy.build_source_sha256"].decode() == manifest["build"]["source_sha256"]
    assert manifest["counts"]["ok"] == n
    print(f"pyarrow {__import__('pyarrow').__version__}: {n} rows, {len(names)} columns checked, {checked_units} input units")
    print("python: 1 passed, 0 failed")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
