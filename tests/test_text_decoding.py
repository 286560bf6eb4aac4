"""Every reader of a user's text file places a byte that is not UTF-8 alike, a byte-order
mark counted: ``fileio.read_text`` (AL files: ``load x.al``, ``ptr al``), ``read_script``
(``ptr fmt``, ``ptr run``), the streamed ``ptr check`` and ``use`` of a library all decode
through ``fileio.decode_utf8``.  The byte is its offset in the file (the mark's three bytes
included), the line the file's line it is on."""
from __future__ import annotations

import io

import pytest

from pointing.lang import fileio
from pointing.lang.errors import PtrError
from pointing.lang.macros import Expander, builtin_table
from pointing.lang.parser import parse
from pointing.lang.tools import Unreadable, cmd_check, read_script

from conftest import Run

BOM = b"\xef\xbb\xbf"

#: (bytes of the file, the bad byte's offset in the file, its line)
CASES = [
    (BOM + b"ab\xff\n", 5, 1),              # a mark, then a bad byte on line 1
    (BOM + b"a\n\xffb\n", 5, 2),            # the old count (from after the mark) said line 1
    (BOM + b"new a\n+\n\xff\n", 11, 3),
    (BOM + b"a\nb\nc\nd\xff", 10, 4),       # no final line break
    (b"ab\xff\n", 2, 1),                    # no mark: nothing to count
    (b"a\n\xffb\n", 2, 2),
]
IDS = ["bom-line1", "bom-line2-near", "bom-line3", "bom-line4-no-newline", "line1", "line2"]


def expand(text, base_dir):
    """The primitives of ``text`` after macro expansion (``use`` read from ``base_dir``)."""
    ex = Expander(builtin_table(), ())
    out = [p for st in parse(text, "main.ptr").statements for p in ex.expand(st, base_dir)]
    return out, ex


def where(byte, line):
    return f"it is not UTF-8 text (byte {byte}, line {line})"


@pytest.mark.parametrize("data, byte, line", CASES, ids=IDS)
def test_decode_utf8_places_the_bad_byte_in_the_file(data, byte, line):
    with pytest.raises(fileio.NotUTF8) as info:
        fileio.decode_utf8(data)
    assert (info.value.byte, info.value.line) == (byte, line)
    assert info.value.reason == where(byte, line)
    assert data[info.value.byte:info.value.byte + 1] == b"\xff"


def test_decode_utf8_drops_the_mark_only_at_the_start():
    assert fileio.decode_utf8(BOM + b"new a\n") == "new a\n"
    assert fileio.decode_utf8(BOM + b"x", first=False) == "\ufeffx"
    assert fileio.decode_utf8(b"a\xffb", "replace") == "a\ufffdb"
    assert fileio.decode_utf8(BOM + b"a\xffb", "replace") == "a\ufffdb"
    # a later piece of a file: its place is counted from what came before
    with pytest.raises(fileio.NotUTF8) as info:
        fileio.decode_utf8(BOM + b"x\n\xff", first=False, offset=100, lines=7)
    assert (info.value.byte, info.value.line) == (105, 9)


@pytest.mark.parametrize("data, byte, line", CASES, ids=IDS)
def test_read_text(tmp_path, data, byte, line):
    f = tmp_path / "m.al"
    f.write_bytes(data)
    with pytest.raises(fileio.FileProblem) as info:
        fileio.read_text(f, "al")
    assert info.value.reason == where(byte, line)
    assert str(info.value) == f"cannot read {f}: {where(byte, line)}"


@pytest.mark.parametrize("data, byte, line", CASES, ids=IDS)
def test_read_script_and_the_streamed_check(tmp_path, data, byte, line):
    f = tmp_path / "s.ptr"
    f.write_bytes(data)
    with pytest.raises(Unreadable) as info:
        read_script(str(f))
    assert str(info.value) == f"cannot read {f}: {where(byte, line)}"
    for block in (1, 2, 3, 4, 64 * 1024):   # blocks that cut the mark and the lines anywhere
        import pointing.lang.tools as T
        old, T.BLOCK = T.BLOCK, block
        try:
            out, err = io.StringIO(), io.StringIO()
            assert cmd_check([str(f)], stdout=out, stderr=err) == 2
        finally:
            T.BLOCK = old
        assert out.getvalue() == ""
        assert f"ptr check: cannot read {f}: {where(byte, line)}\n" in err.getvalue(), block


@pytest.mark.parametrize("data, byte, line", CASES, ids=IDS)
def test_a_library(tmp_path, data, byte, line):
    (tmp_path / "lib.ptr").write_bytes(data)
    with pytest.raises(PtrError) as info:
        expand("use lib.ptr\n", tmp_path)
    assert info.value.message == f"cannot read the library {tmp_path / 'lib.ptr'}: {where(byte, line)}"


def test_a_library_may_begin_with_a_mark_as_a_script_may(tmp_path):
    (tmp_path / "lib.ptr").write_bytes(BOM + b"macro mm = new a\n")
    out, _ = expand("use lib.ptr\nmm\n", tmp_path)
    assert [type(p).__name__ for p in out] == ["New"]
    out, err = io.StringIO(), io.StringIO()
    (tmp_path / "main.ptr").write_text("use lib.ptr\nmm\n")
    assert cmd_check([str(tmp_path / "main.ptr")], stdout=out, stderr=err) == 0, out.getvalue()


@pytest.mark.parametrize("data, byte, line", CASES[:3], ids=IDS[:3])
def test_load_of_an_al_file_at_run_time_and_ptr_al(tmp_path, monkeypatch, capsys, data, byte,
                                                   line):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "m.al").write_bytes(data)
    e = Run().fails("load m.al")
    assert e.message == f"cannot read m.al: {where(byte, line)}"
    from pointing.runtime.cli import main
    assert main(["al", "m.al"]) == 2
    assert f"m.al: {where(byte, line)}" in capsys.readouterr().err
