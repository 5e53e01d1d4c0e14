"""canopy from Python: Monte Carlo dispersion campaigns of multibody parachute flight.

Run a campaign, open one the command line wrote, and read it as Arrow tables::

    import canopy
    c = canopy.run("scenarios/single-chute-descent.yaml", n=200, seed=1, threads=2, out="out/py")
    t = c.table()          # pyarrow.Table: one row per run, units in each field's metadata
    h = c.replay(17)       # pyarrow.Table: run 17's time history, its summary row checked
    c.check()              # the scenario's requirement verdicts, one dict each
    c.report()             # writes the HTML report, returns the path of its index.html
    canopy.validate("my-chute.yaml")   # raises canopy.ScenarioError(file, line, column, field)

The campaigns are the CLI's: the same directory, part files and manifest, the same rows bit
for bit for the same seed whatever the thread count, resumable by either. Runs fly on Rust
threads with the GIL released; Ctrl-C stops a campaign after the runs in flight (the same call
resumes it) and raises KeyboardInterrupt.
"""

from __future__ import annotations

import json
import os
import sys
import time
import warnings

from . import _canopy
from ._canopy import CampaignError, ScenarioError, SimulationError

__all__ = [
    "Campaign",
    "CampaignError",
    "ScenarioError",
    "SimulationError",
    "open",
    "run",
    "validate",
    "build_id",
]

_open = open  # the builtin, before `open` below shadows it


def validate(scenario):
    """Check a scenario file without running it.

    Returns a dict with the counts of its parts, bodies, lines, nodes and events. Raises
    `ScenarioError` (attributes `file`, `line`, `column`, `field`, `message`) located at the
    first problem, with the message `canopy validate` prints.
    """
    return _canopy.validate(os.fspath(scenario))


def build_id():
    """The build identity recorded in every campaign this package writes."""
    return _canopy.build_id()


class _Progress:
    """Progress of a running campaign: a bar updated in place in Jupyter (an HTML display),
    a line rewritten with carriage returns in a terminal, a line per tenth elsewhere."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.handle = None
        self.last_line = 0.0
        self.last_tenth = -1
        try:
            from IPython import get_ipython

            shell = get_ipython()
            self.jupyter = shell is not None and "IPKernelApp" in getattr(shell, "config", {})
        except Exception:
            self.jupyter = False
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    @staticmethod
    def text(p):
        rate = (p["done"] - p["kept"]) / p["elapsed_s"] if p["elapsed_s"] > 0 else 0.0
        kept = f", {p['kept']} kept from before" if p["kept"] else ""
        return (
            f"{p['done']}/{p['total']} runs ({p['failed']} failed{kept}), "
            f"{p['elapsed_s']:.1f} s, {rate:.1f} runs/s"
        )

    def __call__(self, p):
        done, total = p["done"], max(p["total"], 1)
        if self.jupyter:
            from IPython.display import HTML, display

            pct = 100.0 * done / total
            html = HTML(
                f'<progress value="{done}" max="{total}" style="width:40%"></progress> '
                f"{pct:.0f}% &mdash; {self.text(p)}"
            )
            if self.handle is None:
                self.handle = display(html, display_id=True)
            else:
                self.handle.update(html)
        elif self.tty:
            now = time.monotonic()
            if now - self.last_line > 0.1 or done == total:
                self.stream.write("\r" + self.text(p) + ("\n" if done == total else ""))
                self.stream.flush()
                self.last_line = now
        else:
            tenth = 10 * done // total
            if tenth != self.last_tenth:
                self.stream.write(self.text(p) + "\n")
                self.last_tenth = tenth


def run(
    scenario=None,
    *,
    dispersions=None,
    n=500,
    seed=1,
    threads=None,
    out="out/campaign",
    batch_size=100,
    force=False,
    max_run_wall_s=None,
    progress=True,
):
    """Run a dispersed Monte Carlo campaign, as `canopy run`, and return its `Campaign`.

    `scenario` is the scenario file; `dispersions` the dispersion file (default: the file in
    `dispersions/` whose `scenario:` names the scenario). Run i draws from streams derived
    from (seed, i), so any thread count gives the same rows bit for bit. A directory `out`
    that holds the same campaign is resumed (`force=True` starts over); one that holds
    another is refused with `CampaignError`.

    `progress`: True draws a bar (in Jupyter) or a line (in a terminal), False none, or a
    callable taking a dict with `done`, `total`, `failed`, `elapsed_s` and `kept`.

    Ctrl-C stops it after the runs in flight: the complete part files stay, the same call
    resumes from them, and KeyboardInterrupt is raised.
    """
    if progress is True:
        progress = _Progress()
    elif progress is False:
        progress = None
    path = _canopy.run(
        None if scenario is None else os.fspath(scenario),
        dispersions=None if dispersions is None else os.fspath(dispersions),
        n=n,
        seed=seed,
        threads=threads,
        out=os.fspath(out),
        batch_size=batch_size,
        force=force,
        max_run_wall_s=max_run_wall_s,
        progress=progress,
    )
    return Campaign(path)


def open(directory):
    """Open a campaign directory the CLI or `run` wrote (it needs its manifest.json)."""
    return Campaign(directory)


class Campaign:
    """A campaign directory: its summary table, replays, requirement verdicts and report."""

    def __init__(self, directory):
        self.path = os.fspath(directory)
        self.manifest = json.loads(_canopy.manifest_json(self.path))

    def __repr__(self):
        m = self.manifest
        return (
            f"Campaign({self.path!r}: {m['counts']['ok']} ok, {m['counts']['failed']} failed "
            f"of {m['runs']} runs, seed {m['seed']}, {m['scenario_file']})"
        )

    def __len__(self):
        return int(self.manifest["runs"])

    def table(self):
        """The summary rows as a `pyarrow.Table`, in run order: one column per input and
        output (`run_id`, `status`, `in.*`, `line.*.peak_n`, `touchdown.*`, ...), each
        field's metadata holding its `unit`, the schema's metadata the provenance."""
        return _canopy.summary_table(self.path)

    def units(self):
        """{column: unit} of the summary table."""
        return {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in self.table().schema}

    def replay(self, run, history_rate=50.0, with_summary=False):
        """Rerun run `run` alone and return its time history as a `pyarrow.Table` (time_s,
        then per body and line, units in the field metadata).

        The rerun's summary row is compared with the campaign's bit for bit: the history's
        schema metadata holds `canopy.replay.summary_row` (`identical`, or the differences),
        and a difference warns. `with_summary=True` returns `(history, row)`, the row a
        one-row table with the campaign's columns.
        """
        history, row, differences = _canopy.replay(self.path, int(run), history_rate)
        verdict = "identical" if not differences else "differs: " + "; ".join(differences)
        if differences:
            warnings.warn(f"run {run}: the replayed summary row {verdict}", stacklevel=2)
        meta = dict(history.schema.metadata or {})
        meta[b"canopy.replay.summary_row"] = verdict.encode()
        history = history.replace_schema_metadata(meta)
        return (history, row) if with_summary else history

    def check(self):
        """The scenario's requirements judged on the campaign, as `canopy check` does: one
        dict per check (`requirement`, `passed`, `value`, `bound`, `margin`, `worst_run`,
        ...)."""
        return _canopy.check(self.path)

    def report(self, out=None):
        """Write the HTML report (default into the campaign's `report/`) and return the path
        of its index.html."""
        return _canopy.report(self.path, None if out is None else os.fspath(out))
