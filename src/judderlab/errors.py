"""Named exceptions.  Every error judderlab raises on purpose derives from JudderlabError.

The CLI turns a JudderlabError into ``error: <message>`` and exit status 2; anything else
escaping is a bug: exit status 3 with a short message (the traceback with ``--debug``).
"""

from __future__ import annotations

from os import PathLike, fspath

__all__ = [
    "JudderlabError",
    "ModelError",
    "UnitError",
    "InputFileError",
    "RecordDataError",
    "IdentificationError",
    "SimulationError",
    "OutputError",
    "OutputExistsError",
    "WorkLimitError",
    "JudderlabWarning",
]


class JudderlabError(Exception):
    """Base class of all judderlab errors."""


def _located(*parts: str | None) -> str:
    """Join ``file: where: message``, leaving out the parts that are missing."""
    return ": ".join(part for part in parts if part)


def _rebuild(cls: type, message: str, location: dict) -> Exception:
    return cls(message, **location)


class _LocatedError(JudderlabError):
    """An error that says where: ``message``, the ``file`` and one more place, named by
    the subclass's ``_where`` (``field`` or ``channel``); kept when pickled (process
    pools, Dask)."""

    _where = "field"

    def __init__(self, message: str, *, file: str | PathLike[str] | None = None, **where: str | None) -> None:
        unknown = set(where) - {self._where}
        if unknown:
            raise TypeError(f"{type(self).__name__}() got an unexpected keyword argument {sorted(unknown)[0]!r}")
        super().__init__(message)
        self.message = message
        self.file = None if file is None else fspath(file)
        setattr(self, self._where, where.get(self._where))

    def __str__(self) -> str:
        return _located(self.file, getattr(self, self._where), self.message)

    def __reduce__(self):
        return _rebuild, (type(self), self.message, {"file": self.file, self._where: getattr(self, self._where)})


class ModelError(_LocatedError):
    """An invalid model or network description.

    ``str(err)`` reads ``model.toml: components.clutch1.normal_force: expected a force,
    got '500 rpm'``; missing parts are left out.

    Parameters
    ----------
    message : str
        What is wrong.
    file : str or path, optional
        The model file the description came from.
    field : str, optional
        Dotted path of the offending entry, e.g. ``components.clutch1.normal_force``.
    """


class UnitError(ModelError):
    """A value with a missing, unparsable or wrong-dimension unit, or a non-finite value."""


class InputFileError(_LocatedError):
    """A measurement or data file that cannot be read or lacks a required channel.

    ``str(err)`` reads ``run3.tdms: clutch_torque: channel not found``.

    Parameters
    ----------
    message : str
        What is wrong.
    file : str or path, optional
        The file being read.
    channel : str, optional
        The channel concerned.
    """

    _where = "channel"


class RecordDataError(InputFileError, ValueError):
    """Channel arrays that do not make a record (:class:`judderlab.io.Record`): no time, an
    array that is not 1-D, a channel without one value per time sample, values that are not
    numbers (or, for the condition label, not text).

    ``str(err)`` reads ``run3.mf4: torque: has 3 samples, time has 2; expected one value per
    time sample``; ``file`` is set when a reader built the record. A ValueError too, as
    :class:`judderlab.io.Record` raised before (and as numpy does for such arrays).
    """


class IdentificationError(JudderlabError):
    """A friction-law fit that failed or that the data cannot support."""


class SimulationError(JudderlabError):
    """A simulation that could not be carried out (step-size collapse, non-finite state, ...)."""


class OutputError(_LocatedError):
    """An output that cannot or must not be written (see :mod:`judderlab.atomic`).

    ``str(err)`` reads ``--out: /tmp/fakenull is a character device; judderlab writes only
    regular files``: the option, the path and what is wrong with it.

    Parameters
    ----------
    message : str
        What is wrong, as a predicate of the path ("exists; pass --overwrite ...").
    file : str or path, optional
        The output file or folder.
    field : str, optional
        The option that named it, e.g. ``--out``.
    """

    def __str__(self) -> str:
        subject = f"{self.file} {self.message}" if self.file else self.message
        return _located(self.field, subject)


class OutputExistsError(OutputError, FileExistsError):
    """An output that exists (without ``overwrite``) or that is one of the inputs (never
    written over): ``str(err)`` reads ``rec.csv exists; pass overwrite=True (--overwrite) to
    replace it``.

    A FileExistsError too, so that a library caller catching that (what the writers raised
    before) still works; the CLI reports it as any judderlab error, exit status 2.
    """


class WorkLimitError(_LocatedError):
    """A job whose estimated work or memory is above the stated limit (see :mod:`judderlab.limits`).

    Parameters
    ----------
    message : str
        The estimate, the limit and the option that raises it.
    file : str or path, optional
        The input file that asked for the job.
    field : str, optional
        The option or model-file entry that made the job large.
    """


class JudderlabWarning(UserWarning):
    """A problem of the data that does not stop the work (a unit assumed SI, ...).

    The CLI prints it as ``warning: <message>`` on stderr, without a source location.
    """
