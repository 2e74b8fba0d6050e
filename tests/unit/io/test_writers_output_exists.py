"""The library writers refuse an existing output (without ``overwrite``) or an input with
:class:`~judderlab.errors.OutputExistsError`: an OutputError (so a command reaching one
reports ``error: <path> exists ...``, exit status 2) and a FileExistsError (what they raised
before, which library callers may catch). They raised a bare FileExistsError, which the CLI
takes for an internal error (exit status 3, "this is a bug")."""

from __future__ import annotations

from pathlib import Path

import pytest

import judderlab
from judderlab.errors import JudderlabError, OutputError, OutputExistsError
from judderlab.friction.materials import load_material, write_material
from judderlab.identify.export import write_engagements_csv
from judderlab.identify.plots import save_figure
from judderlab.io import write_csv, write_mat, write_mdf4, write_tdms

F8 = Path(judderlab.__file__).parent / "friction" / "data" / "gregori2010_F8.toml"


def _figure():
    from matplotlib.figure import Figure

    return Figure()


WRITERS = {  # name: (file name, write(path, record, **options)); record: the conftest fixture's
    "write_csv": ("r.csv", lambda path, record, **kw: write_csv(path, record, **kw)),
    "write_tdms": ("r.tdms", lambda path, record, **kw: write_tdms(path, record, **kw)),
    "write_mdf4": ("r.mf4", lambda path, record, **kw: write_mdf4(path, record, **kw)),
    "write_mat": ("r.mat", lambda path, record, **kw: write_mat(path, record, **kw)),
    # the target is checked before the analysis is looked at: None stands for one
    "write_engagements_csv": ("e.csv", lambda path, record, **kw: write_engagements_csv(path, None, **kw)),
    "save_figure": ("mu_v.png", lambda path, record, **kw: save_figure(_figure(), path, **kw)),
    "write_material": ("m.toml", lambda path, record, **kw: write_material(path, load_material(F8), **kw)),
}


@pytest.mark.parametrize("name", list(WRITERS))
def test_an_existing_output_is_refused_as_an_output_error_and_a_file_exists_error(tmp_path, record, name):
    filename, write = WRITERS[name]
    path = tmp_path / filename
    path.write_bytes(b"keep me")
    with pytest.raises(OutputExistsError) as info:
        write(path, record)
    error = info.value
    assert isinstance(error, OutputError) and isinstance(error, JudderlabError)
    assert isinstance(error, FileExistsError)  # library callers catching that still work
    assert error.file == str(path)
    assert str(error).startswith(f"{path} exists; ") and "overwrite=True" in str(error)
    assert path.read_bytes() == b"keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == [filename]  # no temporary left


@pytest.mark.parametrize("name", ["write_engagements_csv", "save_figure"])
def test_an_input_record_is_never_written_over_even_with_overwrite(tmp_path, record, name):
    filename, write = WRITERS[name]
    path = tmp_path / filename
    path.write_bytes(b"the record")
    with pytest.raises(OutputExistsError, match="is an input record .*judderlab never overwrites an input") as info:
        write(path, record, inputs=[path], overwrite=True)
    assert isinstance(info.value, FileExistsError) and info.value.file == str(path)
    assert path.read_bytes() == b"the record"


@pytest.mark.parametrize("name", ["write_csv", "save_figure", "write_material"])
def test_a_directory_is_never_written_even_with_overwrite(tmp_path, record, name):
    filename, write = WRITERS[name]
    (tmp_path / filename).mkdir()
    with pytest.raises(OutputError, match="is a directory; judderlab writes only regular files"):
        write(tmp_path / filename, record, overwrite=True)
    assert (tmp_path / filename).is_dir()
