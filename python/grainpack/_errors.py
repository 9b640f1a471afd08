"""The exceptions grainpack raises (besides OSError for the operating system's errors and
KeyboardInterrupt for Ctrl-C)."""


class GrainpackError(Exception):
    """An error of the grainpack library: a deposition that failed (the message names the draw),
    LAMMPS, the friction solver's limits; the base of the two below."""


class ParameterError(GrainpackError, ValueError):
    """A keyword with a value the library refuses; ``parameter`` names it as the keyword is
    spelt (``dx``, ``max_events``, ``friction``), or describes a parameter no keyword sets."""

    def __init__(self, message: str, parameter: str) -> None:
        super().__init__(message)
        self.parameter = parameter


class InputError(GrainpackError, ValueError):
    """A file, grading or packing that is not usable (the message names the file and field)."""
