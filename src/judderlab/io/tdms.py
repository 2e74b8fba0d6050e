"""NI TDMS records (nptdms): ``read_tdms``, ``iter_chunks``, ``write_tdms``.

Channels are looked up in one group: ``group=`` by name, else the first group holding
the required channels.  The unit of a channel is its ``unit_string`` property (the NI
convention; ``unit`` is accepted too).  Time is the channel mapped to ``time``; when
there is none, the waveform properties of the first data channel (``wf_start_offset``,
``wf_increment``, in seconds) give it.  The file is opened with ``TdmsFile.open``, so
only the selected channels are read, block by block.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
import os
from os import PathLike, fspath
from pathlib import Path

import numpy as np

from judderlab.atomic import write_atomic
from judderlab.errors import InputFileError, JudderlabError
from judderlab.io.channels import ALL_CHANNELS, resolve_channels
from judderlab.io.record import Record, Source, refuse_existing, wanted_channels

__all__ = ["read_tdms", "iter_chunks", "write_tdms"]

_WAVEFORM = "(waveform time)"


def _open(file: str):
    from nptdms import TdmsFile

    from judderlab.inputfile import check_input_file

    if os.path.lexists(file):  # regular files only (a FIFO would block); a missing one: "cannot open"
        check_input_file(file, "record", kind="record")
    import logging

    class _Collect(logging.Handler):  # nptdms only logs a truncated segment: make it an error
        def __init__(self):
            super().__init__(logging.WARNING)
            self.messages = []

        def emit(self, record):
            self.messages.append(record.getMessage())

    collect = _Collect()
    logger = logging.getLogger("nptdms")
    # nptdms's own handlers (on nptdms.reader, ...) print the warning as a stray line: set aside
    muted = {name: list(lg.handlers) for name, lg in logging.root.manager.loggerDict.items()
             if isinstance(lg, logging.Logger) and (name == "nptdms" or name.startswith("nptdms."))}
    for name, handlers in muted.items():
        for h in handlers:
            logging.getLogger(name).removeHandler(h)
    logger.addHandler(collect)
    propagate, logger.propagate = logger.propagate, False
    try:
        tdms = TdmsFile.open(file)
    except OSError as exc:
        raise InputFileError(f"cannot open: {exc.strerror or exc}", file=file) from None
    except Exception as exc:  # nptdms raises ValueError and others on corrupt files
        raise InputFileError(f"not a readable TDMS file ({exc})", file=file) from None
    finally:
        logger.removeHandler(collect)
        logger.propagate = propagate
        for name, handlers in muted.items():
            for h in handlers:
                logging.getLogger(name).addHandler(h)
    damaged = [m for m in collect.messages if "less data than expected" in m or "not a multiple" in m
               or "truncat" in m.lower()]
    if damaged:
        tdms.close()
        raise InputFileError(f"truncated or damaged TDMS file: {damaged[0]} (a segment ends before its data; "
                             "the channels would be silently short)", file=file)
    return tdms


def _unit(channel) -> str | None:
    props = channel.properties
    unit = props.get("unit_string", props.get("unit"))
    return None if unit is None else str(unit)


class _TdmsSource(Source):
    def __init__(self, path, channel_map, group, columns):
        self.file = fspath(path)
        self.fmt = "tdms"
        wanted, required = wanted_channels(columns)
        try:
            self._read_header(channel_map, group, wanted, required)
        except JudderlabError:
            raise
        except Exception as exc:  # noqa: BLE001 - nptdms on damaged metadata (lengths, properties)
            raise InputFileError(f"not a readable TDMS file ({type(exc).__name__}: {exc})", file=self.file) from None
        self.extra = {"group": self.group}

    def _read_header(self, channel_map, group, wanted, required):
        with _open(self.file) as tdms:
            groups = tdms.groups()
            if not groups or not any(len(g.channels()) for g in groups):
                raise InputFileError("empty file: no channels", file=self.file)
            if group is not None:
                names = [g.name for g in groups]
                if group not in names:
                    raise InputFileError(f"group {group!r} not found; groups found: "
                                         f"{', '.join(map(repr, names))}", file=self.file)
                candidates = [tdms[group]]
            else:
                candidates = groups
            first_error = None
            for candidate in candidates:
                native = [c.name for c in candidate.channels()]
                try:
                    channels = resolve_channels(native, channel_map, wanted,
                                                [r for r in required if r != "time"],
                                                file=self.file)
                except InputFileError as exc:
                    first_error = first_error or exc
                    continue
                break
            else:
                raise first_error
            self.group = candidate.name
            self._resolve_time(candidate, channels)
            self.channels = channels
            self.units = {c: (_unit(candidate[n]) if n != _WAVEFORM else "s")
                          for c, n in channels.items()}
            lengths = {c: len(candidate[n]) for c, n in channels.items() if n != _WAVEFORM}
            self.length = max(lengths.values(), default=0)
            for c, n in lengths.items():
                if n != self.length:
                    raise InputFileError(f"channel has {n} samples, others have "
                                         f"{self.length}", file=self.file,
                                         channel=channels[c])

    def _resolve_time(self, group, channels):
        """Fill in waveform time when no time channel exists (a real one always wins)."""
        if "time" in channels:
            self.waveform = None
            return
        data = [n for c, n in channels.items() if c != "time" and c != "condition"]
        props = group[data[0]].properties if data else {}
        if "wf_increment" not in props:
            found = [c.name for c in group.channels()]
            raise InputFileError("required channel not found and no waveform timing "
                                 "(wf_increment) on the data channels; channels found: "
                                 f"{', '.join(map(repr, found))}", file=self.file,
                                 channel="time")
        self.waveform = (float(props.get("wf_start_offset", 0.0)), float(props["wf_increment"]))
        channels["time"] = _WAVEFORM

    def raw_blocks(self, block_rows):
        with _open(self.file) as tdms:
            group = tdms[self.group]
            for start in range(0, self.length, block_rows):
                stop = min(start + block_rows, self.length)
                out = {}
                for canonical, native in self.channels.items():
                    if native == _WAVEFORM:
                        t0, dt = self.waveform
                        out[canonical] = t0 + dt * np.arange(start, stop, dtype=np.float64)
                    else:
                        try:
                            out[canonical] = group[native][start:stop]
                        except Exception as exc:  # noqa: BLE001 - nptdms on a damaged data segment
                            raise InputFileError(f"not a readable TDMS file (damaged data: {type(exc).__name__}: "
                                                 f"{exc})", file=self.file, channel=native) from None
                yield out


def read_tdms(path: str | PathLike[str], channel_map: Mapping[str, str] | None = None,
              group: str | None = None, *, columns: Iterable[str] | None = None
              ) -> tuple[Record, dict]:
    """Read a TDMS record into canonical SI channels.

    Parameters
    ----------
    path : str or path
        The ``.tdms`` file.
    channel_map : mapping, optional
        ``{native channel name: canonical name}``, before the default aliases.
    group : str, optional
        Group to read; default the first group with the required channels.
    columns : iterable of str, optional
        Canonical channels to load (``time`` always); see :func:`judderlab.io.read_csv`.

    Returns
    -------
    (Record, dict)
        Channels in SI and metadata (:mod:`judderlab.io.record`, plus ``group``).

    Raises
    ------
    InputFileError
        As :func:`judderlab.io.read_csv`; also an unknown group or channels of unequal
        length.
    """
    return _TdmsSource(path, channel_map, group, columns).read()


def iter_chunks(path: str | PathLike[str], channel_map: Mapping[str, str] | None = None,
                group: str | None = None, *, chunk_seconds: float,
                columns: Iterable[str] | None = None) -> Iterator[tuple[Record, dict]]:
    """Read a TDMS record as ``(Record, metadata)`` chunks of ``chunk_seconds``.

    Only the selected channels are read from disk, one block at a time.
    """
    return _TdmsSource(path, channel_map, group, columns).chunks(chunk_seconds)


def write_tdms(path: str | PathLike[str], record: Record, *, group: str = "judderlab",
               overwrite: bool = False) -> Path:
    """Write ``record`` to a TDMS file, one float64 channel per canonical channel.

    Channels carry the SI unit in ``unit_string``; ``time`` is an explicit channel, so
    :func:`read_tdms` gives back the same values exactly.  Written atomically; refuses an
    existing ``path`` unless ``overwrite``.

    Raises
    ------
    judderlab.errors.OutputExistsError
        ``path`` exists and ``overwrite`` is false (an OutputError and a
        FileExistsError).
    """
    from nptdms import ChannelObject, GroupObject, TdmsWriter

    path = refuse_existing(path, overwrite)

    def write(tmp: str) -> None:
        objects = [GroupObject(group)]
        for name in record.channels:
            values = getattr(record, name)
            properties = {"unit_string": ALL_CHANNELS[name].si_unit} if name != "condition" else {}
            objects.append(ChannelObject(group, name, np.asarray(values),
                                         properties=properties))
        with TdmsWriter(tmp) as writer:
            writer.write_segment(objects)

    return write_atomic(path, write)
