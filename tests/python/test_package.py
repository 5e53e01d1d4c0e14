"""The `canopy` Python package, installed (`pip install ./python`), against the CLI's own
campaigns: the issue's snippet on the tutorial scenario, the table's rows and units, replay
equal to the campaign's row bit for bit, thread-count independence, resume, Ctrl-C, located
scenario errors. Run from the repository root: `python -m pytest tests/python/test_package.py`.
"""

import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest

import canopy

SCENARIO = "scenarios/single-chute-descent.yaml"
DISPERSIONS = "tests/data/dispersions-test.yaml"
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(autouse=True)
def at_repo_root(monkeypatch):
    monkeypatch.chdir(REPO)


def bits(table):
    """Every column as a list, floats by their bit patterns (NaN-safe equality)."""
    out = {}
    for name in table.schema.names:
        col = table.column(name).combine_chunks()
        if pa.types.is_floating(col.type):
            col = col.view(pa.uint64())
        out[name] = col.to_pylist()
    return out


def test_the_snippet_runs_on_the_tutorial_scenario(tmp_path):
    out = tmp_path / "py"
    seen = []
    c = canopy.run(SCENARIO, n=200, seed=1, threads=2, out=out, progress=seen.append)
    assert seen and seen[-1]["done"] == 200 and seen[-1]["total"] == 200
    t = c.table()
    assert isinstance(t, pa.Table)
    assert t.num_rows == 200 == len(c)
    assert t.column("run_id").to_pylist() == list(range(200))
    # the units the part files carry, field by field
    parts = sorted((out / "summary").glob("part-*.parquet"))
    on_disk = pq.read_schema(parts[0])
    for field in on_disk:
        assert t.schema.field(field.name).metadata[b"unit"] == field.metadata[b"unit"]
    assert c.units()["run_id"] == "1"
    assert any(u == "m/s" for u in c.units().values())
    # the same rows pyarrow reads from the files
    assert bits(t) == bits(pa.concat_tables([pq.read_table(p) for p in parts]).replace_schema_metadata(None))

    h, row = c.replay(17, with_summary=True)
    assert h.schema.metadata[b"canopy.replay.summary_row"] == b"identical"
    assert h.column("time_s").to_pylist()[0] == 0.0 and h.num_rows > 10
    assert h.schema.field("time_s").metadata[b"unit"] == b"s"
    assert bits(row) == bits(t.slice(17, 1).select(row.schema.names))

    verdicts = c.check()
    assert verdicts and all({"requirement", "passed", "margin"} <= set(v) for v in verdicts)
    assert all(isinstance(v["passed"], bool) for v in verdicts)

    index = c.report()
    assert os.path.basename(index) == "index.html" and os.path.getsize(index) > 1000


def test_the_cli_campaign_opens_and_reads_the_same(tmp_path):
    cli = tmp_path / "cli"
    py = tmp_path / "py"
    canopy_bin = os.environ.get("CANOPY_BIN")
    if not canopy_bin:
        pytest.fail("set CANOPY_BIN to the canopy binary (the CLI the package is compared with)")
    args = ["--dispersions", DISPERSIONS, "-n", "12", "--seed", "3", "--batch-size", "5"]
    subprocess.run([canopy_bin, "run", *args, "--threads", "1", "--quiet", "--out", str(cli)], check=True)
    a = canopy.open(cli)
    b = canopy.run(dispersions=DISPERSIONS, n=12, seed=3, batch_size=5, threads=2, out=py, progress=False)
    assert bits(a.table()) == bits(b.table())
    # the CLI's part files: the same files, columns, units, values bit for bit and provenance
    # but for the build keys (a binary built at another commit records another), by the
    # repository's independent comparison
    assert sorted(os.listdir(cli / "summary")) == sorted(os.listdir(py / "summary"))
    r = subprocess.run([sys.executable, "scripts/compare_campaigns.py", str(cli), str(py)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert a.replay(4).schema.metadata[b"canopy.replay.summary_row"] == b"identical"


def test_a_campaign_resumes_and_another_is_refused(tmp_path):
    out = tmp_path / "c"
    canopy.run(dispersions=DISPERSIONS, n=6, seed=2, batch_size=2, out=out, progress=False)
    os.remove(out / "summary" / "part-000001.parquet")
    kept = []
    canopy.run(dispersions=DISPERSIONS, n=6, seed=2, batch_size=2, out=out, progress=kept.append)
    assert kept[-1]["kept"] == 4 and kept[-1]["done"] == 6
    with pytest.raises(canopy.CampaignError, match="seed"):
        canopy.run(dispersions=DISPERSIONS, n=6, seed=9, batch_size=2, out=out, progress=False)


def test_ctrl_c_stops_a_campaign_which_then_resumes(tmp_path):
    out = tmp_path / "c"
    calls = []

    def interrupt_after_first_batch(p):
        calls.append(p)
        if len(calls) == 1:
            # a real SIGINT, as Ctrl-C sends it, delivered to this process
            threading.Timer(0.01, os.kill, (os.getpid(), signal.SIGINT)).start()

    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt, match="resumes"):
        canopy.run(dispersions=DISPERSIONS, n=400, seed=4, batch_size=2, threads=1, out=out,
                   progress=interrupt_after_first_batch)
    assert time.monotonic() - start < 60
    parts = sorted(os.listdir(out / "summary"))
    assert 1 <= len(parts) < 200, "stopped early, with the complete batches written"
    for p in parts:
        assert pq.read_table(out / "summary" / p).num_rows == 2
    # the same call resumes: the batches written are kept, the rest run
    seen = []
    c = canopy.run(dispersions=DISPERSIONS, n=400, seed=4, batch_size=2, threads=2, out=out,
                   progress=seen.append)
    assert seen[-1]["done"] == 400 and seen[-1]["kept"] == 2 * len(parts)
    assert c.table().column("run_id").to_pylist() == list(range(400))


def test_validate_raises_a_located_scenario_error(tmp_path):
    ok = canopy.validate(SCENARIO)
    assert ok["bodies"] >= 1
    bad = tmp_path / "bad.yaml"
    text = open(SCENARIO).read().replace("mass_kg: ", "mass_kg: -", 1)
    bad.write_text(text)
    with pytest.raises(canopy.ScenarioError) as e:
        canopy.validate(bad)
    err = e.value
    assert err.file == str(bad) and err.line > 0 and err.column > 0
    assert "mass_kg" in err.field
    assert str(bad) in str(err) and f":{err.line}:" in str(err)
    # the CLI's message, word for word
    canopy_bin = os.environ.get("CANOPY_BIN")
    if canopy_bin:
        r = subprocess.run([canopy_bin, "validate", str(bad)], capture_output=True, text=True)
        assert r.returncode == 2 and str(err) in r.stderr


def test_a_missing_file_is_a_scenario_error_naming_it(tmp_path):
    with pytest.raises(canopy.ScenarioError) as e:
        canopy.run(tmp_path / "nope.yaml", dispersions=DISPERSIONS, out=tmp_path / "x")
    assert "nope.yaml" in str(e.value) and e.value.line == 0
