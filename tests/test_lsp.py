"""``ptr lsp`` end to end: pygls's own client starts the server as a process (``python -m
pointing.runtime.lsp`` and ``ptr lsp``) and talks to it over its stdin/stdout."""
import asyncio
import os
import subprocess
import sys
from pathlib import Path

from lsprotocol import types as T   # pygls: the extra pointing[lsp], which the test extra installs
from pygls.lsp.client import LanguageClient
from pygls.uris import from_fs_path

from pointing.lang.tools import cmd_check

ROOT = Path(__file__).resolve().parent.parent
LIB = ROOT / "programs" / "lib" / "teach.ptr"
SCRIPT = ROOT / "programs" / "with_library.ptr"


class Session:
    """One server process and a client; collects the diagnostics it publishes."""

    def __init__(self, *cmd):
        self.cmd = cmd or (sys.executable, "-m", "pointing.runtime.lsp")
        self.client = LanguageClient("test-client", "1")
        self.diagnostics: dict[str, list] = {}
        self.logs: list[str] = []
        self.event = asyncio.Event()

        @self.client.feature(T.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def publish(params: T.PublishDiagnosticsParams):
            self.diagnostics[params.uri] = params.diagnostics
            self.event.set()

        @self.client.feature(T.WINDOW_LOG_MESSAGE)
        def log(params: T.LogMessageParams):
            self.logs.append(params.message)

    async def start(self, root=ROOT):
        await self.client.start_io(*self.cmd)
        await asyncio.wait_for(self.client.initialize_async(T.InitializeParams(
            capabilities=T.ClientCapabilities(), root_uri=from_fs_path(str(root)))), 60)
        self.client.initialized(T.InitializedParams())

    async def diagnostics_of(self, uri, timeout=30):
        self.diagnostics.pop(uri, None)
        while uri not in self.diagnostics:
            self.event.clear()
            await asyncio.wait_for(self.event.wait(), timeout)
        return self.diagnostics[uri]

    async def open(self, path_or_uri, text, version=1):
        uri = path_or_uri if ":" in str(path_or_uri)[:8] else from_fs_path(str(path_or_uri))
        self.diagnostics.pop(uri, None)
        self.client.text_document_did_open(T.DidOpenTextDocumentParams(
            T.TextDocumentItem(uri=uri, language_id="ptr", version=version, text=text)))
        return uri, await self.diagnostics_of(uri)

    async def change(self, uri, version, edits):
        """edits: (start line, start char, end line, end char, new text), 0-based."""
        self.diagnostics.pop(uri, None)
        changes = [T.TextDocumentContentChangePartial(
            range=T.Range(T.Position(a, b), T.Position(c, d)), text=t) for a, b, c, d, t in edits]
        self.client.text_document_did_change(T.DidChangeTextDocumentParams(
            T.VersionedTextDocumentIdentifier(uri=uri, version=version), changes))
        return await self.diagnostics_of(uri)

    def pos(self, uri, line, char):
        return dict(text_document=T.TextDocumentIdentifier(uri=uri),
                    position=T.Position(line=line, character=char))

    async def stop(self):
        try:
            await asyncio.wait_for(self.client.shutdown_async(None), 20)
            self.client.exit(None)
        finally:
            await self.client.stop()


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 180))


def check_heads(tmp_path, name, text):
    """What ptr check prints for a text: (line, col, message) of each problem."""
    import io
    f = tmp_path / name
    f.write_text(text, encoding="utf-8")
    out = io.StringIO()
    cmd_check([str(f)], stdout=out, stderr=io.StringIO())
    heads = []
    for line in out.getvalue().splitlines():
        if line.startswith(str(f) + ":"):
            rest = line[len(str(f)) + 1:]
            ln, col, sev, msg = rest.split(":", 3)
            heads.append((int(ln), int(col), msg.strip()))
    return f, heads


BROKEN = ("new bracket\n"
          "n:←\n"
          "a:←1; +\n"
          "print 1 2\n"
          "macro m $x\n"
          "  a:←$y\n"
          "end\n"
          "recrod\n")


def test_diagnostics_are_those_of_ptr_check_and_follow_edits(tmp_path):
    f, heads = check_heads(tmp_path, "broken.ptr", BROKEN)
    assert len(heads) == 5  # two syntax errors, then the check's three

    async def go():
        s = Session()
        await s.start(tmp_path)
        try:
            uri, diags = await s.open(f, BROKEN)
            got = [(d.range.start.line + 1, d.range.start.character + 1,
                    d.message.split("\nhint: ")[0]) for d in diags]
            assert got == heads
            assert all(d.source == "ptr" for d in diags)
            first = diags[0]
            assert first.severity == T.DiagnosticSeverity.Error
            recrod = diags[-1]
            assert (recrod.range.start.line, recrod.range.start.character,
                    recrod.range.end.character) == (7, 0, 6)   # the whole word
            assert "did you mean record?" in recrod.message
            # fix line 2, then break line 1: diagnostics follow each edit
            diags = await s.change(uri, 2, [(1, 3, 1, 3, "bracket")])
            assert [d.range.start.line for d in diags] == [3, 2, 5, 7]
            diags = await s.change(uri, 3, [(0, 0, 0, 11, "new")])
            assert diags[0].range.start.line == 0 and "unexpected" in diags[0].message
            # a whole new text, good this time: no diagnostics
            diags = await s.change(uri, 4, [(0, 0, 8, 0, "new a\nnonrigid\n")])
            assert list(diags) == []
        finally:
            await s.stop()
    run(go())


def test_completion_hover_definition_references_symbols_formatting(tmp_path):
    lib_dir = tmp_path / "lib"
    lib_dir.mkdir()
    (lib_dir / "teach.ptr").write_text(LIB.read_text(encoding="utf-8"), encoding="utf-8")
    script = tmp_path / "s.ptr"
    text = ("use lib/teach.ptr\n"
            "{ lift: up by $d }\n"
            "macro lift $d = dz $d\n"
            "teach bracket bracket\n"
            "lift 2\n"
            "\n")
    script.write_text(text, encoding="utf-8")

    async def go():
        s = Session()
        await s.start(tmp_path)
        try:
            uri, diags = await s.open(script, text)
            assert list(diags) == []
            c = s.client
            # completion at the start of the empty last line
            res = await c.text_document_completion_async(T.CompletionParams(**s.pos(uri, 5, 0)))
            labels = {i.label: i for i in res.items}
            for w in ("new", "rigid", "macro", "kill", "construct", "inverse", "n:", "a:",
                      "setfid", "dz", "teach", "point3", "lift"):
                assert w in labels, w
            assert labels["teach"].kind == T.CompletionItemKind.Function
            assert labels["teach"].detail == "macro teach $name $frame"
            # a macro's parameters inside its body
            diags = await s.change(uri, 2, [(2, 21, 2, 21, " $")])
            res = await c.text_document_completion_async(T.CompletionParams(**s.pos(uri, 2, 23)))
            assert [i.label for i in res.items] == ["$d"]
            assert res.items[0].text_edit.range.start.character == 22  # replaces the '$'
            diags = await s.change(uri, 3, [(2, 21, 2, 23, "")])
            assert list(diags) == []
            # hover: a word, a built-in macro, a library macro with its leading comment
            h = await c.text_document_hover_async(T.HoverParams(**s.pos(uri, 1, 0)))
            assert h is None  # a comment
            h = await c.text_document_hover_async(T.HoverParams(**s.pos(uri, 2, 2)))
            assert h is not None, s.logs
            assert h.contents.value.startswith("macro NAME $p")
            h = await c.text_document_hover_async(T.HoverParams(**s.pos(uri, 2, 17)))
            assert "macro dz $d" in h.contents.value and "built-in macro" in h.contents.value
            h = await c.text_document_hover_async(T.HoverParams(**s.pos(uri, 3, 2)))
            assert "macro teach $name $frame" in h.contents.value
            assert "teach NAME FRAME: a new part NAME" in h.contents.value
            assert (h.range.start.line, h.range.start.character, h.range.end.character) == (3, 0, 5)
            h = await c.text_document_hover_async(T.HoverParams(**s.pos(uri, 4, 1)))
            assert "lift: up by $d" in h.contents.value
            # go to definition: into the library, and into this file
            d = await c.text_document_definition_async(T.DefinitionParams(**s.pos(uri, 3, 1)))
            assert len(d) == 1 and d[0].uri == from_fs_path(str((lib_dir / "teach.ptr").resolve()))
            lib_lines = (lib_dir / "teach.ptr").read_text(encoding="utf-8").split("\n")
            assert lib_lines[d[0].range.start.line][d[0].range.start.character:
                                                    d[0].range.end.character] == "teach"
            d = await c.text_document_definition_async(T.DefinitionParams(**s.pos(uri, 4, 0)))
            assert [(x.uri, x.range.start.line, x.range.start.character) for x in d] == [(uri, 2, 6)]
            # references of point3, defined in the library, called by teach and feature there
            lib_uri = from_fs_path(str((lib_dir / "teach.ptr").resolve()))
            lib_text = (lib_dir / "teach.ptr").read_text(encoding="utf-8")
            _, lib_diags = await s.open(lib_dir / "teach.ptr", lib_text)
            assert list(lib_diags) == []
            line = next(i for i, t in enumerate(lib_lines) if t.startswith("macro point3"))
            refs = await c.text_document_references_async(T.ReferenceParams(
                context=T.ReferenceContext(include_declaration=True), **s.pos(lib_uri, line, 8)))
            assert {(r.uri, lib_lines[r.range.start.line].strip()) for r in refs} == {
                (lib_uri, "macro point3 $frame"), (lib_uri, "point3 $frame")}
            assert len(refs) == 3
            # references of teach: the call in s.ptr, found from the library
            line = next(i for i, t in enumerate(lib_lines) if t.startswith("macro teach"))
            refs = await c.text_document_references_async(T.ReferenceParams(
                context=T.ReferenceContext(include_declaration=False), **s.pos(lib_uri, line, 7)))
            assert [(r.uri, r.range.start.line) for r in refs] == [(uri, 3)]
            # document symbols: the macros of a file
            syms = await c.text_document_document_symbol_async(T.DocumentSymbolParams(
                text_document=T.TextDocumentIdentifier(uri=lib_uri)))
            assert [x.name for x in syms] == ["point3", "teach", "feature", "fidcal"]
            assert syms[0].detail == "macro point3 $frame"
            # formatting: ptr fmt's text
            _, _ = await s.open(tmp_path / "ugly.ptr", "NEW  Bracket;a:<-  2.50\n")
            edits = await c.text_document_formatting_async(T.DocumentFormattingParams(
                text_document=T.TextDocumentIdentifier(uri=from_fs_path(str(tmp_path / "ugly.ptr"))),
                options=T.FormattingOptions(tab_size=2, insert_spaces=True)))
            assert [e.new_text for e in edits] == ["new bracket; a:←2.5\n"]
            assert s.logs == [] or not any("internal error" in m for m in s.logs)
        finally:
            await s.stop()
    run(go())


def test_a_broken_document_never_stops_the_server(tmp_path):
    texts = ["macro", "macro m\n", "{", "\"", "use", "use nowhere.ptr\nnowhere 1 2",
             "a:←v 1 2 \u00e9\x00\x01", "macro m $a $a = $b", "end\nend", "\ud7ff" * 3 + "\n" * 5,
             "n:←" * 200, "macro a = b\nmacro b = a\na", "use s.ptr\n"]

    async def go():
        s = Session()
        await s.start(tmp_path)
        try:
            uri, _ = await s.open(tmp_path / "s.ptr", "new a\n")
            version = 1
            for t in texts:
                version += 1
                n_lines = 400
                diags = await s.change(uri, version, [(0, 0, n_lines, 0, t)])
                assert isinstance(diags, (list, tuple))
                for line in range(0, 3):
                    for char in (0, 1, 3, 50):
                        p = s.pos(uri, line, char)
                        await s.client.text_document_completion_async(T.CompletionParams(**p))
                        await s.client.text_document_hover_async(T.HoverParams(**p))
                        await s.client.text_document_definition_async(T.DefinitionParams(**p))
                await s.client.text_document_document_symbol_async(T.DocumentSymbolParams(
                    text_document=T.TextDocumentIdentifier(uri=uri)))
                await s.client.text_document_formatting_async(T.DocumentFormattingParams(
                    text_document=T.TextDocumentIdentifier(uri=uri),
                    options=T.FormattingOptions(tab_size=2, insert_spaces=True)))
            # still alive and right
            diags = await s.change(uri, version + 1, [(0, 0, 400, 0, "n:←\n")])
            assert len(diags) == 1 and diags[0].range.start.line == 0
            assert not any("internal error" in m for m in s.logs), s.logs
        finally:
            await s.stop()
    run(go())


def test_ptr_lsp_command_and_utf16_columns(tmp_path):
    """`ptr lsp` (the console script) serves too; columns are UTF-16 code units."""
    ptr = Path(sys.executable).parent / "ptr"
    cmd = (str(ptr), "lsp") if ptr.exists() else (sys.executable, "-m", "pointing.runtime.cli", "lsp")
    text = "{ 😀 } a:←←\n"

    async def go():
        s = Session(*cmd)
        await s.start(tmp_path)
        try:
            uri, diags = await s.open(tmp_path / "u.ptr", text)
            assert len(diags) == 1
            # the second '←' is character 9 in code points (ptr check's column 10), 10 in
            # UTF-16 units (the emoji takes two)
            assert (diags[0].range.start.line, diags[0].range.start.character) == (0, 10)
            h = await s.client.text_document_hover_async(T.HoverParams(**s.pos(uri, 0, 8)))
            assert h.contents.value.startswith("a:") or "A:" in h.contents.value
            assert (h.range.start.character, h.range.end.character) == (7, 9)
        finally:
            await s.stop()
    run(go())


def test_the_server_imports_no_drake_and_no_runtime_session():
    code = ("import sys\n"
            "import pointing.runtime.lsp as L\n"
            "from pointing.lang import ide\n"
            "an = ide.analyse('use lib/teach.ptr\\nteach a a\\n', 'programs/with_library.ptr')\n"
            "ide.diagnostics(an); ide.completions(an, 2, 1); ide.hover(an, 2, 1)\n"
            "L.make_server()\n"
            "bad = [m for m in sys.modules if m.startswith(('pydrake', 'pointing.runtime.session',"
            " 'pointing.runtime.arm', 'prompt_toolkit', 'numpy'))]\n"
            "assert not bad, bad\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr


def test_without_pygls_ptr_lsp_names_the_extra(tmp_path):
    """With pygls hidden, `ptr lsp` says which extra to install (and no traceback)."""
    hide = tmp_path / "hide"
    hide.mkdir()
    (hide / "pygls").mkdir()
    (hide / "pygls" / "__init__.py").write_text("raise ImportError('No module named pygls')\n")
    env = dict(os.environ, PYTHONPATH=str(hide) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-m", "pointing.runtime.cli", "lsp"], capture_output=True,
                       text=True, env=env, stdin=subprocess.DEVNULL, timeout=60)
    assert r.returncode == 2
    assert "pip install 'pointing[lsp]'" in r.stderr and "Traceback" not in r.stderr
