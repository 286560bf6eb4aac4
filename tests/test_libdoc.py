"""ptr doc: a Markdown reference of a library's macros."""
import io
import subprocess
import sys
from pathlib import Path

from pointing.lang.libdoc import cmd_doc, document_library

ROOT = Path(__file__).resolve().parent.parent
TEACH = ROOT / "programs" / "lib" / "teach.ptr"
BUILTIN = ROOT / "lang" / "library" / "builtin.ptr"


def doc(path, shown=None):
    md, errors = document_library(path.read_text(encoding="utf-8"), str(path), shown or str(path))
    assert errors == []
    return md


def section(md, name):
    start = md.index(f"## {name}\n")
    end = md.find("\n## ", start + 1)
    return md[start:end if end > 0 else None]


def test_teach_library():
    md = doc(TEACH, "programs/lib/teach.ptr")
    assert md.startswith("# `teach.ptr`\n\nteach.ptr — a small macro library of a user's own")
    assert "| [`teach $name $frame`](#teach) | teach NAME FRAME: a new part NAME, located by " \
           "pointing at FRAME, then affixed to D: nonrigidly. |" in md
    point3 = section(md, "point3")
    assert "```ptr\nmacro point3 $frame\n```" in point3
    assert "point3 FRAME: the person points at three places" in point3
    assert "- defined in `programs/lib/teach.ptr`, line 11 (a block macro)" in point3
    assert "- calls `record` (built in)" in point3
    assert "- called by `teach`, `feature`" in point3
    assert "- calls `point3` (line 11)" in section(md, "teach")
    assert "- calls `setfid` (built in)" in section(md, "fidcal")
    assert [line for line in md.splitlines() if line.startswith("## ")] == [
        "## point3", "## teach", "## feature", "## fidcal"]


def test_builtin_library():
    md = doc(BUILTIN, "builtin.ptr")
    assert [line[3:] for line in md.splitlines() if line.startswith("## ")] == [
        "setfid", "record", "dx", "dy", "dz", "x", "y", "z", "goto"]
    assert "The built-in macro library of the pointing system." in md
    dz = section(md, "dz")
    assert "macro dz $d" in dz and "dx d, dy d, dz d: move M: by d" in dz
    assert "- defined in `builtin.ptr`, line 32\n- calls no macro" in dz
    assert "x c, y c, z c:" in section(md, "z")


def test_a_library_using_another(tmp_path):
    (tmp_path / "base.ptr").write_text("{ up: lift } \nmacro up $d = dz $d\n", encoding="utf-8")
    (tmp_path / "top.ptr").write_text("use base.ptr\nmacro hop = up 1; nowhere\n", encoding="utf-8")
    md = doc(tmp_path / "top.ptr", "top.ptr")
    assert "Uses `base.ptr`." in md
    assert "- calls `up` (`base.ptr`, line 2), `nowhere` (not defined anywhere it can see)" in md


def test_ptr_doc_command(tmp_path):
    out = tmp_path / "ref.md"
    r = subprocess.run([sys.executable, "-m", "pointing.runtime.cli", "doc", str(TEACH),
                        str(BUILTIN), "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    text = out.read_text(encoding="utf-8")
    assert "# `teach.ptr`" in text and "# `builtin.ptr`" in text
    bad = tmp_path / "bad.ptr"
    bad.write_text("macro ok = a:←1\nmacro broken = a:←←\n", encoding="utf-8")
    so, se = io.StringIO(), io.StringIO()
    assert cmd_doc([str(bad)], stdout=so, stderr=se) == 1
    assert "## ok" in so.getvalue() and "2:19: error: unexpected '←'" in se.getvalue()
    so, se = io.StringIO(), io.StringIO()
    assert cmd_doc([str(tmp_path / "missing.ptr")], stdout=so, stderr=se) == 2
    assert "cannot read" in se.getvalue() and "Traceback" not in se.getvalue()
