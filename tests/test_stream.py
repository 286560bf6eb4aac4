"""ptr check streams (lang/stream.py): the text is read, parsed and checked a run of statements
at a time, and what it prints is exactly what the whole-text check prints (check_text):
the same messages, positions, excerpts and order, on the programs and on random and
hostile texts."""
import glob
import io
import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pointing.lang import stream as S
from pointing.lang.checker import check_text
from pointing.lang.formatter import format_statement
from pointing.lang.recover import MAX_ERRORS
from pointing.lang.tools import Unreadable, cmd_check, read_script
from test_formatter import statement as random_statement
from test_recover import BROKEN

ROOT = Path(__file__).resolve().parent.parent


def whole(text, name="t.ptr", base_dir=None):
    """What ptr check printed before it streamed: the whole text's check, rendered."""
    ps = check_text(text, name, base_dir=base_dir)
    return ("".join(p.render() + "\n" for p in ps), sum(p.severity != "warning" for p in ps),
            sum(p.severity == "warning" for p in ps))


def streamed(text, name="t.ptr", lines=3, piece=7, base_dir=None):
    out = io.StringIO()
    pieces = [text[i:i + piece] for i in range(0, len(text), piece)]
    e, w = S.check_stream(pieces, name, out=out, chunk_lines=lines, base_dir=base_dir)
    return out.getvalue(), e, w


def same(text, name="t.ptr", sizes=((1, 1), (2, 5), (3, 64), (7, 3), (S.CHUNK_LINES, 1 << 20)),
         base_dir=None):
    want = whole(text, name, base_dir)
    for lines, piece in sizes:
        got = streamed(text, name, lines, piece, base_dir)
        assert got == want, (lines, piece, text)
    return want


@pytest.fixture
def small_buffers(monkeypatch):
    """Spill the rendered problems and the waiting actions to disk almost at once."""
    monkeypatch.setattr(S, "SPOOL_BYTES", 64)
    monkeypatch.setattr(S, "QUEUE_RECORDS", 2)


# -- the programs and the checker's own cases ---------------------------------------------
PROGRAMS = sorted(glob.glob(str(ROOT / "programs" / "**" / "*.ptr"), recursive=True)) + \
    sorted(glob.glob(str(ROOT / "tests" / "data" / "*.ptr")))


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda p: os.path.relpath(p, ROOT))
def test_the_programs_stream_as_they_check_whole(path):
    text = Path(path).read_text(encoding="utf-8-sig")
    same(text, path, base_dir=Path(path).parent)


def test_the_benchmark_script_streams_as_it_checks_whole():
    from bench.scripts import generate
    text = generate(3000)
    assert same(text, "g.ptr", sizes=((50, 4096), (S.CHUNK_LINES, 1 << 20))) == ("", 0, 0)


MIXED = """\
new a
n:←
a:←1; b:←2; +
print 1 2
hand touch bracket
macro two $x
  a:←$x
  { a comment; over
    two lines } a:←$x
  +
end
two 3
two
macro one = a:←1; b:←; xpart
bogus bogus ←
{ a comment
  of three
  lines }
hand touch bracket::bore
k:↑
free
macro open
  a:←1
macro after = print a:↑
after
xpart\r
print "x;y" # ; a comment\r
hand touch fiducial
hand joints 1 2 3
z:←@world
edit a:
two 1 2
unknown_macro 5
last"""


def test_a_text_with_every_kind_of_problem(small_buffers):
    out, e, w = same(MIXED)
    assert e >= 10 and w == 2
    # the order is the whole check's: every syntax error first, then the check's findings
    heads = [ln for ln in out.splitlines() if ln.startswith("t.ptr:")]
    kinds = [": error: unexpected" in h or ": error: expected" in h for h in heads]
    assert kinds[0] and not kinds[-1]


def test_the_waiting_actions_come_at_their_statements(small_buffers):
    text = "".join(f"hand touch bracket\n+\n" for _ in range(20)) + "free\nfree\nxpart\n"
    out, e, w = same(text)
    assert (e, w) == (21, 18)
    lines = [ln for ln in out.splitlines() if ln.startswith("t.ptr:")]
    assert lines[0].startswith("t.ptr:2:1: error: + needs two values")
    assert lines[2].startswith("t.ptr:5:1: warning: hand touch is never carried out")
    assert lines[3].startswith("t.ptr:6:1: error: + needs two values")
    assert lines[-1].startswith("t.ptr:43:1: error: xpart needs a value")


def test_macros_defined_over_many_lines_and_blocks_over_runs(small_buffers):
    body = "".join(f"  a:←{i}\n  {{ c{i}\n  }}\n" for i in range(30))
    text = f"macro big $x\n{body}  b:←$x\n  +\nend\nbig 1\nbig\nbig 1 2\n" \
           f"macro big2\n{body}\nbig2\nn:←\nbig 7\n"
    same(text)
    out = streamed(text, lines=2, piece=3)[0]
    assert "t.ptr:97:1: error: macro BIG takes 1 argument ($x), got 2\n    big 1 2\n" in out
    assert "BIG is defined at t.ptr:1:1" in out


def test_more_syntax_errors_than_the_budget():
    text = "".join("print 1 2\n+\n" if i % 3 else "hand touch bracket\n" for i in range(3 * MAX_ERRORS))
    out, e, w = same(text, sizes=((1, 1000), (5, 77), (S.CHUNK_LINES, 1 << 20)))
    assert out.count(": error: unexpected") + out.count(": error: expected") >= MAX_ERRORS


def test_an_unclosed_comment_runs_to_the_end():
    same("new a\nn:←\n+\nnew b { never closed\nnew c\nxpart\n" + "print 1\n" * 50)


def test_crlf_and_no_final_newline():
    same("a:←1\r\nb:←\r\n+\r\nxpart\r\nmacro m\r\n  +\r\nend\r\nm\r\nm 1")
    same("xpart")
    same("")
    same("\n\n\n")
    same("macro m\n  +\nend")


def test_use_of_a_library_with_problems(tmp_path):
    (tmp_path / "lib.ptr").write_text("macro two = a:←2\nmacro bad\n  a:←←\nend\n",
                                      encoding="utf-8")
    (tmp_path / "ok.ptr").write_text("macro three = a:←3\n", encoding="utf-8")
    (tmp_path / "run.ptr").write_text("print 1\n", encoding="utf-8")
    text = "print 1\n" * 5 + "use ok.ptr\nthree\n+\nuse lib.ptr\nuse run.ptr\nuse nowhere.ptr\n+\n"
    same(text, str(tmp_path / "s.ptr"), base_dir=tmp_path)


# -- random and hostile texts ----------------------------------------------------------------
CHECK_TROUBLE = ["+", "xpart", "free", "joy", "hand touch bracket", "hand clear", "k:↑",
                 "a:←v 1 2 3; b:←1; *", "n:↑", "print a:↑", "edit a:", "set speed 5",
                 "hand joints 1 2", "calibrate 2", "a:←1; a:←2; +; print a:↑",
                 "macro m $x = a:←$x; +", "m", "m 1", "m 1 2", "macro r = r", "r",
                 "macro w $x $y = a:←$x", "w 1 2", "use nowhere.ptr", "kill world",
                 "macro blk $p", "  hand touch $p", "  a:←$p", "end", "blk bracket", "blk",
                 "macro hand = free", "{", "}", "{ c }", "{ a; b", "# x { y", '"', 'print "a;b"',
                 "macro", "macro = x", "end end", "fit plane 3", "1e999", "a:←1e400"]

line = st.one_of(random_statement.map(format_statement), st.sampled_from(BROKEN),
                 st.sampled_from(CHECK_TROUBLE), st.text(max_size=12))


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(items=st.lists(line, max_size=25), crlf=st.booleans(), final=st.booleans(),
       lines=st.integers(1, 6), piece=st.integers(1, 40))
def test_random_texts_stream_as_they_check_whole(items, crlf, final, lines, piece):
    text = ("\r\n" if crlf else "\n").join(items) + ("\n" if final and items else "")
    assert streamed(text, lines=lines, piece=piece) == whole(text)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=st.lists(st.sampled_from(list("ab1 :←;+\n\r{}#\"$=@|v.-\x00\u2028") +
                                     ["macro ", "end", "print ", "hand touch ", "free", "\n"]),
                    max_size=60).map("".join),
       lines=st.integers(1, 4))
def test_hostile_texts_stream_as_they_check_whole(text, lines):
    assert streamed(text, lines=lines, piece=5) == whole(text)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(items=st.lists(st.sampled_from(CHECK_TROUBLE + ["hand touch bracket"] * 5), max_size=60))
def test_random_texts_with_spilled_buffers(small_buffers, items):
    text = "\n".join(items) + "\n"
    assert streamed(text, lines=2, piece=9) == whole(text)


# -- ptr check itself: files, bytes, standard input --------------------------------------------
def old_cmd_check(paths, stdin=None):
    """ptr check as it was: the whole file read, then check_text."""
    out, err = io.StringIO(), io.StringIO()
    errors = warnings = files = unreadable = 0
    for path in paths:
        try:
            name, text = read_script(path, stdin)
        except Unreadable as e:
            print(f"ptr check: {e}", file=err)
            unreadable += 1
            continue
        files += 1
        got, e, w = whole(text, name, Path(path).parent if path != "-" else None)
        out.write(got)
        errors, warnings = errors + e, warnings + w
    return out.getvalue(), (errors, warnings, files, unreadable)


def new_cmd_check(paths, stdin=None):
    out, err = io.StringIO(), io.StringIO()
    code = cmd_check(paths, stdout=out, stderr=err, stdin=stdin)
    return code, out.getvalue(), err.getvalue()


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(parts=st.lists(st.one_of(st.sampled_from(CHECK_TROUBLE + BROKEN).map(
    lambda s: (s + "\n").encode()), st.binary(max_size=6),
    st.sampled_from([b"\xef\xbb\xbf", b"\xff", b"\xe2\x86", b"\xed\xa0\x80", b"\r\n", b"\xc3\xa9"])),
    max_size=12), block=st.integers(1, 9))
def test_bytes_files_stream_as_they_check_whole(tmp_path, monkeypatch, parts, block):
    """Invalid UTF-8 anywhere (then nothing is printed for the file, as before), byte-order
    marks, CRLF, lines cut across the blocks read."""
    import pointing.lang.tools as T
    monkeypatch.setattr(T, "BLOCK", block)
    f = tmp_path / "b.ptr"
    f.write_bytes(b"".join(parts))
    want_out, (e, w, files, unreadable) = old_cmd_check([str(f)])
    code, out, err = new_cmd_check([str(f)])
    assert out == want_out
    if unreadable:
        assert code == 2 and "not UTF-8 text" in err
        assert err.count("ptr check: cannot read") == 1 and "Traceback" not in err
    else:
        assert code == (1 if e else 0)
        assert err.endswith(f"{e} error{'s' * (e != 1)}, {w} warning{'s' * (w != 1)} in 1 file\n")


def test_not_utf8_says_where_in_the_file(tmp_path):
    f = tmp_path / "bom.ptr"
    f.write_bytes(b"\xef\xbb\xbfnew a\n+\n\xff\n")
    code, out, err = new_cmd_check([str(f)])
    assert (code, out) == (2, "")
    assert f"cannot read {f}: it is not UTF-8 text (byte 11, line 3)" in err
    with pytest.raises(Unreadable, match=r"\(byte 11, line 3\)"):
        read_script(str(f))


def test_stdin_streams_too():
    text = "a:←1\nn:←\n+\nhand touch bracket\n"
    want = old_cmd_check(["-"], io.StringIO(text))[0]
    assert new_cmd_check(["-"], io.StringIO(text))[1] == want

    class Bytes(io.StringIO):
        def __init__(self, data):
            super().__init__()
            self.buffer = io.BytesIO(data)

    code, out, err = new_cmd_check(["-"], Bytes(text.encode()))
    assert out == want and code == 1
    code, out, err = new_cmd_check(["-"], Bytes(b"new a\n\xff\n"))
    assert (code, out) == (2, "") and "cannot read <stdin>: it is not UTF-8 text (byte 6, line 2)" in err


def test_a_file_too_large_is_refused_before_anything_is_printed(tmp_path, monkeypatch):
    from pointing.lang import fileio
    monkeypatch.setitem(fileio.LIMITS, "script", 100)
    f = tmp_path / "big.ptr"
    f.write_text("+\n" * 60, encoding="utf-8")
    code, out, err = new_cmd_check([str(f)])
    assert (code, out) == (2, "") and "more than the 100 bytes a script file may be" in err

    code, out, err = new_cmd_check(["-"], io.StringIO("+\n" * 60))  # standard input, too
    assert (code, out) == (2, "") and "cannot read standard input: it is more than" in err


def test_the_chunks_are_the_text():
    text = MIXED * 3
    for lines in (1, 2, 5, 100):
        for piece in (1, 3, 1000):
            got = list(S.chunks([text[i:i + piece] for i in range(0, len(text), piece)], lines))
            assert "".join(t for t, _, _ in got) == text
            assert [first for _, _, first in got] == [True] + [False] * (len(got) - 1)
            n = 1
            for t, line, _ in got:
                assert line == n
                n += t.count("\n")


def test_a_runs_text_is_made_in_one_place_and_placed_in_the_whole_text():
    """_Text.of_run makes a run's text for both parses of check_stream (the quick cut and the
    careful one): the first run as it is, a later one after a line break, its lines counted
    from the line it begins on."""
    from pointing.lang.recover import parse_all
    first = S._Text.of_run("new a\n", 1, True, "f.ptr")
    later = S._Text.of_run("x\nnew b\n", 7, False, "f.ptr")
    assert (str(first), first.off, first.name) == ("new a\n", 0, "f.ptr")
    assert (str(later), later.off, later.name) == ("\nx\nnew b\n", 5, "f.ptr")
    for t, line, text in ((first, 1, "new a"), (later, 8, "new b")):
        st = parse_all(t, "f.ptr").program.statements[-1]
        pos = S._whole(st.pos)
        assert (pos.line, pos.source.line(pos.line)) == (line, text)
    runs = S.Runs(["a:←1\n", "x\n" * 4, "new b\n"], lines=2)
    text, line, is_first, _ = runs.take(careful=True)
    runs.advance()
    text, line, is_first, _ = runs.take(careful=True)
    t = S._Text.of_run(text, line, is_first, "f.ptr")
    assert S._whole(parse_all(t, "f.ptr").program.statements[0].pos).line == line
