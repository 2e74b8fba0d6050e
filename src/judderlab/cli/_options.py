"""Option and argument types shared by the commands (``Annotated`` types for typer).

Each factory returns the ``Annotated`` type of one recurring parameter, with the help text
of the command that uses it, so that a command reads ``as_json: Json("Print ...") = False``
instead of repeating the option's names, metavar and flags::

    out: OutDir("Write ... to DIR.") = None
    overwrite: Overwrite() = False              # "Replace an existing output folder DIR."
    law: Laws('Clutch friction law, e.g. ...') = None

Standard library and typer only (``judderlab --help`` stays fast).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

__all__ = ["Conditions", "Damping", "FailOnJudder", "InputFile", "Json", "Law", "Laws", "MaterialFile", "OutDir",
           "Overwrite", "Preset", "Speeds", "Xlsx", "write_xlsx_summary"]

# an input file: must exist, be a file and be readable (typer checks before the command runs)
_INPUT = {"exists": True, "dir_okay": False, "readable": True}


def Json(help: str = "Print the result as JSON."):  # noqa: N802 - a type, named like one
    """``--json``: machine-readable output on stdout."""
    return Annotated[bool, typer.Option("--json", help=help)]


def Overwrite(help: str = "Replace an existing output folder DIR."):  # noqa: N802
    """``--overwrite``: replace existing outputs."""
    return Annotated[bool, typer.Option("--overwrite", help=help)]


def FailOnJudder(help: str):  # noqa: N802
    """``--fail-on-judder``: exit status 1 on a judder verdict."""
    return Annotated[bool, typer.Option("--fail-on-judder", help=help)]


def OutDir(help: str):  # noqa: N802
    """``--out DIR`` / ``-o DIR``: the output folder (optional)."""
    return Annotated[Path | None, typer.Option("--out", "-o", metavar="DIR", show_default=False, help=help)]


def Laws(help: str):  # noqa: N802
    """``--law LAW``, repeatable: friction laws in the text form (``linear(mu0=0.5, gradient=-0.003)``)."""
    return Annotated[list[str] | None, typer.Option("--law", metavar="LAW", show_default=False, help=help)]


def Law(help: str):  # noqa: N802
    """``--law LAW``, once."""
    return Annotated[str | None, typer.Option("--law", metavar="LAW", show_default=False, help=help)]


def Conditions(help: str):  # noqa: N802
    """``--condition NAME``, repeatable: conditions of a material."""
    return Annotated[list[str] | None, typer.Option("--condition", metavar="NAME", show_default=False, help=help)]


def Speeds(help: str):  # noqa: N802
    """``--speed SPEED``, repeatable: motor speeds with their unit (``500rpm``)."""
    return Annotated[list[str] | None, typer.Option("--speed", metavar="SPEED", show_default=False, help=help)]


def Damping(help: str):  # noqa: N802
    """``--damping C``: a fixed machine damping with its unit or in N*m*s/rad."""
    return Annotated[str | None, typer.Option("--damping", metavar="C", show_default=False, help=help)]


def Preset(help: str):  # noqa: N802
    """``--preset NAME``: a shipped vehicle preset (:func:`judderlab.vehicle.load_vehicle`)."""
    return Annotated[str | None, typer.Option("--preset", metavar="NAME", show_default=False, help=help)]


_NAMES_TOO = " A shipped material's name (F6, F8, F9) stands for its file."


def _shipped_material_path(value):
    """The file of a shipped material named ``value`` (``F6``, ``gregori2010_F8``, any case), else
    ``value``; then the checks ``exists=True`` would make (an existing file, not a folder)."""
    if value is None:
        return None
    if isinstance(value, (list, tuple)):
        return [_shipped_material_path(v) for v in value]
    text = str(value)
    path = Path(text)
    if not path.exists():
        from judderlab.friction.materials import _could_be_a_name, shipped_material_file, shipped_material_names

        found = shipped_material_file(text)
        if found is not None:
            return Path(found)
        if _could_be_a_name(text):
            raise typer.BadParameter(f"file {text!r} does not exist and no shipped material has that name "
                                     f"(shipped: {', '.join(shipped_material_names())})")
    if not path.exists():
        raise typer.BadParameter(f"file {text!r} does not exist")
    if path.is_dir():
        raise typer.BadParameter(f"file {text!r} is a directory")
    return path


def MaterialFile(help: str):  # noqa: N802
    """``--material M.toml``: a material file or a shipped material's name (optional)."""
    return Annotated[Path | None, typer.Option("--material", metavar="M.toml", show_default=False,
                                               help=help + _NAMES_TOO, callback=_shipped_material_path)]


def InputFile(kind, *names: str, metavar: str, help: str, argument: bool = False,  # noqa: N802
              material: bool = False, **more):
    """An input file option (``names``) or, with ``argument``, argument: must exist and be readable.

    ``material``: a material file, or a shipped material's name standing for its file.
    """
    checks = dict(_INPUT)
    if material:
        checks = {"callback": _shipped_material_path}
        help += _NAMES_TOO
    info = (typer.Argument(metavar=metavar, help=help, **checks, **more) if argument
            else typer.Option(*names, metavar=metavar, help=help, **checks, **more))
    return Annotated[kind, info]


def Xlsx(help: str = "Write the summary table (one row per case, units in the header row, verdict cells "  # noqa: N802
                     "coloured like the report) to FILE.xlsx; needs judderlab[excel]."):
    """``--xlsx FILE``: the summary table as an Excel sheet (:func:`judderlab.xlsx.write_xlsx`)."""
    return Annotated[Path | None, typer.Option("--xlsx", metavar="FILE.xlsx", show_default=False, help=help)]


def write_xlsx_summary(path, data, *, overwrite: bool, verdict_column: str = "verdict", verdict_classes=None,
                       check: bool = False):
    """Write (or, with ``check``, only check before any work) the ``--xlsx`` file of a command
    (``verdict_classes``: :func:`judderlab.xlsx.write_xlsx`'s colour class per row).

    Every command's ``--xlsx`` comes here: a name not ending in ``.xlsx`` is refused (ModelError,
    exit status 2), as ``--out`` of ``identify`` refuses a material file not ending in ``.toml``."""
    from judderlab.atomic import check_output_target
    from judderlab.errors import ModelError

    if Path(path).suffix.lower() != ".xlsx":  # an Excel workbook under a .csv name opens as neither
        raise ModelError(f"expected an .xlsx file name, got {str(path)!r}", field="--xlsx")
    if check:
        check_output_target(path, overwrite=overwrite, field="--xlsx")
        from judderlab.xlsx import _openpyxl

        _openpyxl()  # a missing extra is said before the run, not after it
        return None
    from judderlab.xlsx import write_xlsx

    return write_xlsx(path, data, verdict_column=verdict_column, verdict_classes=verdict_classes,
                      overwrite=overwrite, field="--xlsx")
