"""Type stubs of grainpack's native module (python/src/lib.rs), which ``grainpack`` re-exports."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]

FLOOR: int
"""A contact's ``b`` for the floor (-1)."""
LEFT: int
"""A contact's ``b`` for the left wall (-2)."""
RIGHT: int
"""A contact's ``b`` for the right wall (-3)."""
STRATEGIES: List[str]
"""Every strategy's registry name: envelope, rapier-fixed, rapier-dynamic, rolling,
envelope-reference, lammps."""
__version__: str

class Packing:
    """A packing of disks in a box: ``grainpack pack``'s result and file."""

    @property
    def x(self) -> npt.NDArray[np.float64]:
        """Centre x of every disk, mm, in deposition order (read-only view, no copy)."""
    @property
    def y(self) -> npt.NDArray[np.float64]:
        """Centre y of every disk, mm (read-only view, no copy)."""
    @property
    def r(self) -> npt.NDArray[np.float64]:
        """Radius of every disk, mm (read-only view, no copy)."""
    @property
    def drop_x(self) -> npt.NDArray[np.float64]:
        """Drop point of every disk's draw, mm (read-only view, no copy)."""
    @property
    def draw(self) -> npt.NDArray[np.uintp]:
        """Index of every disk's draw in the draw sequence (read-only view, no copy)."""
    @property
    def discarded(self) -> npt.NDArray[np.uintp]:
        """Draw indices of the discarded trials."""
    @property
    def unsettled(self) -> npt.NDArray[np.uintp]:
        """Draw indices of the disks that did not come to rest."""
    @property
    def box(self) -> Dict[str, float]:
        """The box: ``width``, ``height`` (H), ``overfill`` (ΔH), mm."""
    @property
    def method(self) -> str:
        """The method that made it: envelope, rapier, rolling, lammps."""
    @property
    def parameters(self) -> Optional[Dict[str, Any]]:
        """The strategy's parameters as the file records them."""
    @property
    def draws(self) -> Optional[Dict[str, Any]]:
        """Where the draws came from: ``grading``, ``rng``, ``seed``, ``width``."""
    @property
    def run_info(self) -> Optional[Dict[str, Any]]:
        """The whole run as the file records it."""
    def __len__(self) -> int: ...
    def analyze(
        self,
        window: Optional[Tuple[float, float, float, float]] = None,
        tolerance: Optional[float] = None,
    ) -> Dict[str, Any]:
        """Void ratio, contacts, coordination, fabric and grading (``grainpack analyze``)."""
    def contacts(self, tolerance: Optional[float] = None) -> Dict[str, Any]:
        """Contacts as arrays ``a``, ``b``, ``normal`` (n × 2), ``gap``; and ``tolerance``."""
    def check(self, tolerance: Optional[float] = None) -> Dict[str, Any]:
        """``grainpack check``'s verdict: ``passes``, ``verdict``, ``geometry``, ``unsettled``."""
    def check_physics(
        self,
        *,
        engine: Optional[str] = None,
        friction: Optional[float] = None,
        wall_friction: Optional[float] = None,
        threshold: Optional[float] = None,
        time_limit: Optional[float] = None,
        nudge: Optional[float] = None,
        pile: Optional[str] = None,
        ranks: Optional[int] = None,
    ) -> Dict[str, Any]:
        """``grainpack check --physics``: the report with ``passes`` and ``verdict``."""
    def forces(
        self,
        friction: Optional[float] = None,
        least_friction: bool = False,
        *,
        wall_friction: Optional[float] = None,
        density: Optional[float] = None,
        tolerance: Optional[float] = None,
        max_iterations: Optional[int] = None,
    ) -> Dict[str, Any]:
        """Contact forces under self-weight: ``feasible``, ``verdict``, ``mu_star``,
        ``summary`` and arrays per contact and per disk."""
    def to_json(self, path: _Path) -> None:
        """Writes the packing as ``grainpack pack -o FILE`` does."""

def pack(
    grading: Optional[_Path] = None,
    seed: Union[int, str, None] = None,
    method: Optional[str] = None,
    *,
    rng: Optional[str] = None,
    draws: Optional[_Path] = None,
    width: Optional[float] = None,
    height: Optional[float] = None,
    overfill: Optional[float] = None,
    max_discards: Optional[int] = None,
    max_particles: Optional[int] = None,
    dx: Optional[float] = None,
    reference: bool = False,
    friction: Optional[float] = None,
    time_limit: Optional[float] = None,
    pile: Optional[str] = None,
    max_steps: Optional[int] = None,
    roll_off: Optional[str] = None,
    max_events: Optional[int] = None,
    contacts: bool = False,
) -> Packing:
    """Forms a packing as ``grainpack pack`` does with the same flags (None: the flag's
    default)."""

def read(path: _Path) -> Packing:
    """Reads a packing file."""

def compare(
    scenario_path: _Path,
    output_dir: Optional[_Path] = None,
    *,
    threads: Optional[int] = None,
    friction: Optional[Sequence[float]] = None,
) -> str:
    """Runs a comparison scenario and writes its report; returns the path of report.md."""
