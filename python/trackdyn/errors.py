"""The exceptions trackdyn raises.

Every error of the engine is a :class:`TrackdynError`; its subclasses say
what went wrong, and each carries the message the ``trackdyn`` program
prints, the scenario ``file`` and, where there is one, the ``key_path``
of the offending key (``bodies.body.mass_kg``; arrays of tables are
addressed by their ``name``)::

    try:
        trackdyn.run(trackdyn.preset("quarter-car", ["bodies.body.mass_kg=-1"]))
    except trackdyn.ScenarioError as e:
        print(e.key_path)          # bodies.body.mass_kg
"""

from __future__ import annotations

__all__ = [
    "TrackdynError",
    "ScenarioError",
    "NumericalError",
    "TrackdynIOError",
    "OptionError",
    "CancelledError",
]


class TrackdynError(Exception):
    """Base class of every trackdyn error.

    Attributes:
        message: the whole message (context, then the cause).
        file: the scenario file the error is about, or None.
        key_path: the key path in the scenario, or None.
    """

    def __init__(self, message: str, file: str | None = None, key_path: str | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.key_path = key_path

    def __reduce__(self):  # keep the attributes through pickle (Dask)
        return (type(self), (self.message, self.file, self.key_path))


class ScenarioError(TrackdynError, ValueError):
    """The scenario cannot be used: not TOML, an unknown or wrong key, a
    value out of range, a ``--set`` override that does not apply. ``key_path``
    names the key."""


class NumericalError(TrackdynError, ArithmeticError):
    """A numerical or modelling failure: no static equilibrium, an
    integration that stopped, a linear analysis the model does not admit."""


class TrackdynIOError(TrackdynError, OSError):
    """A file could not be read (the scenario or a file it names)."""


class OptionError(TrackdynError, ValueError):
    """An option out of its range or a name the model does not have (a
    channel, wheel, path or element)."""


class CancelledError(TrackdynError):
    """The analysis was cancelled (by the progress callback)."""
