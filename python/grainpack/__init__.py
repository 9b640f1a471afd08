"""grainpack: loose 2D packings of disks formed by sequential deposition (Konishi 1971),
cross-checked against rigid-body physics, from Python.

A thin layer over the Rust library (the ``grainpack`` crate): every function calls it, and the
packings it makes are the command line's, byte for byte once written.

>>> import grainpack
>>> packing = grainpack.pack(grading="A", seed=1, method="rolling")
>>> len(packing), packing.x.shape
(39, (39,))

``pack`` forms a packing, ``read`` reads a packing file, ``compare`` runs a comparison scenario;
a ``Packing`` has numpy arrays ``x``, ``y``, ``r``, ``draw`` and the methods ``analyze``,
``contacts``, ``check``, ``check_physics``, ``forces`` and ``to_json``. Bad input raises
``ParameterError`` (a ``ValueError`` naming the keyword) or ``InputError``; the type stubs
(``_grainpack.pyi``) describe every signature.
"""

from ._errors import GrainpackError, InputError, ParameterError
from ._grainpack import (
    FLOOR,
    LEFT,
    RIGHT,
    STRATEGIES,
    Packing,
    __version__,
    compare,
    pack,
    read,
)

__all__ = [
    "FLOOR",
    "LEFT",
    "RIGHT",
    "STRATEGIES",
    "GrainpackError",
    "InputError",
    "Packing",
    "ParameterError",
    "__version__",
    "compare",
    "pack",
    "read",
]
