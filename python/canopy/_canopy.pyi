"""Type stubs of the native module `canopy._canopy` (Rust, pyo3)."""

from os import PathLike
from typing import Any, Callable, Optional, Union

import pyarrow

_Path = Union[str, PathLike[str]]

class ScenarioError(Exception):
    file: str
    line: int
    column: int
    field: str
    message: str

class CampaignError(Exception): ...
class SimulationError(Exception): ...

def validate(scenario: _Path) -> dict[str, Any]: ...
def build_id() -> str: ...
def run(
    scenario: Optional[_Path] = None,
    *,
    dispersions: Optional[_Path] = None,
    n: int = 500,
    seed: int = 1,
    threads: Optional[int] = None,
    out: _Path = "out/campaign",
    batch_size: int = 100,
    force: bool = False,
    max_run_wall_s: Optional[float] = None,
    progress: Optional[Callable[[dict[str, Any]], object]] = None,
) -> str: ...
def summary_table(dir: _Path) -> pyarrow.Table: ...
def manifest_json(dir: _Path) -> str: ...
def replay(
    dir: _Path, run: int, history_rate: float = 50.0
) -> tuple[pyarrow.Table, pyarrow.Table, list[str]]: ...
def check(dir: _Path) -> list[dict[str, Any]]: ...
def report(dir: _Path, out: Optional[_Path] = None) -> str: ...
