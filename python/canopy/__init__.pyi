"""Type stubs of the `canopy` package."""

from os import PathLike
from typing import Any, Callable, Literal, Optional, Union, overload

import pyarrow

from ._canopy import CampaignError as CampaignError
from ._canopy import ScenarioError as ScenarioError
from ._canopy import SimulationError as SimulationError

_Path = Union[str, PathLike[str]]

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
    progress: Union[bool, Callable[[dict[str, Any]], object]] = True,
) -> Campaign: ...
def open(directory: _Path) -> Campaign: ...

class Campaign:
    path: str
    manifest: dict[str, Any]
    def __init__(self, directory: _Path) -> None: ...
    def __len__(self) -> int: ...
    def table(self) -> pyarrow.Table: ...
    def units(self) -> dict[str, str]: ...
    @overload
    def replay(
        self, run: int, history_rate: float = 50.0, with_summary: Literal[False] = False
    ) -> pyarrow.Table: ...
    @overload
    def replay(
        self, run: int, history_rate: float = 50.0, *, with_summary: Literal[True]
    ) -> tuple[pyarrow.Table, pyarrow.Table]: ...
    def check(self) -> list[dict[str, Any]]: ...
    def report(self, out: Optional[_Path] = None) -> str: ...
