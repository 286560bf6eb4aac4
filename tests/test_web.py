"""``ptr serve`` without a browser: the token, the Origin check, one operator and its watchers,
the journal and --resume, the downloads, completion and the live check, the cameras' panel.

These run a session without an arm (no Drake) in a child process and talk to it as the page
does (HTTP and its websocket, through aiohttp's client); tests/test_web_browser.py drives the
page itself in Chromium.
"""
from __future__ import annotations

import asyncio
import io
import json
import subprocess
import sys
import zipfile

import pytest

pytest.importorskip("aiohttp")   # in the test extra; ptr serve says how to install it

from web_support import Served, receiver, ws_session  # noqa: E402


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("serve")
    s = Served("--no-arm", "--journal", str(cwd / "j.ptr"), cwd=cwd)
    yield s
    s.close()


def _get(url, **headers):
    import urllib.error
    import urllib.request
    req = urllib.request.Request(url, headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.read(), dict(r.headers)
    except urllib.error.HTTPError as e:
        return e.code, e.read(), dict(e.headers)


def test_every_request_needs_the_token(served):
    assert served.url.startswith("http://127.0.0.1:") and len(served.token) >= 32
    for path in ("/", "/static/pendant.js", "/download/al", "/ws"):
        status, body, _ = _get(served.base + path)
        assert status == 401, path
        status, _, _ = _get(served.base + path + "?token=" + "x" * 32)
        assert status == 403, path
    status, body, headers = _get(served.url)
    assert status == 200 and b'aria-label="command"' in body
    assert "default-src 'self'" in headers["Content-Security-Policy"]
    assert headers["Referrer-Policy"] == "no-referrer"
    cookie = headers["Set-Cookie"].split(";")[0]
    assert "HttpOnly" in headers["Set-Cookie"] and "SameSite=Strict" in headers["Set-Cookie"]
    status, body, _ = _get(served.base + "/static/pendant.js", Cookie=cookie)   # the page's files
    assert status == 200 and b"WebSocket" in body
    # Nothing on the page comes from elsewhere.
    for name in ("/", "/static/pendant.js", "/static/pendant.css"):
        text = _get(served.base + name + "?token=" + served.token)[1].decode()
        assert "https://" not in text and "http://" not in text, name


def test_the_websocket_checks_its_origin(served):
    import aiohttp

    async def steps(ws, receive):
        return await receive("hello")
    for origin in ("http://evil.example", "null", None):
        with pytest.raises(aiohttp.WSServerHandshakeError) as e:
            ws_session(served, steps, origin=origin)
        assert e.value.status == 403, origin
    assert ws_session(served, steps)["type"] == "hello"


def test_one_operator_others_watch_and_take_control_when_it_is_released(served):
    async def steps(ws_a, recv_a):
        hello_a = await recv_a("hello")
        assert hello_a["control"]
        import aiohttp
        async with aiohttp.ClientSession() as http:
            async with http.ws_connect(f"{served.base}/ws?token={served.token}",
                                       headers={"Origin": served.base}) as ws_b:
                recv_b = receiver(ws_b, 60)
                hello_b = await recv_b("hello")
                assert not hello_b["control"] and hello_b["roles"]["operator"] == hello_a["you"]
                await ws_b.send_json({"type": "run", "text": "new watched"})
                refused = await recv_b("refused")
                assert f"{hello_a['you']} controls the session" in refused["why"]
                await ws_b.send_json({"type": "take"})
                assert "must release it first" in (await recv_b("refused"))["why"]
                # The operator's statement: both pages see its echo, its output and the regions.
                await ws_a.send_json({"type": "run", "text": "new plate; print 2.5"})
                seen = []
                while not any(line[1] == "2.5" for line in seen):
                    seen += (await recv_b("log"))["lines"]
                assert ["echo", "* new plate; print 2.5"] in seen
                while True:
                    r = await recv_b("regions")
                    if not r["status"]["busy"] and any("PLATE" in t["text"] for t in r["tree"]):
                        break
                assert [t["text"].split()[1] for t in r["tree"] if t["n"]] == ["-PLATE"]
                await ws_a.send_json({"type": "release"})
                assert (await recv_b("roles"))["operator"] is None
                await ws_b.send_json({"type": "take"})
                assert (await recv_b("roles"))["operator"] == hello_b["you"]
                await ws_a.send_json({"type": "run", "text": "new other"})
                assert "watches" in (await recv_a("refused"))["why"]
                await ws_b.send_json({"type": "run", "text": "kill plate"})
                while not any("kill plate" in line[1] for line in (await recv_b("log"))["lines"]):
                    pass
                await ws_b.send_json({"type": "release"})
                await recv_b("roles")
        return True
    assert ws_session(served, steps)



def test_the_operators_tab_reloaded_gets_control_back_and_other_pages_watch(served):
    """The operator's page goes away: control waits for its tab (its key), which gets it back,
    with the whole output; another page watches meanwhile, and may take it only while the
    operator's page is away.  The same tab connecting again replaces its old socket."""
    import aiohttp

    from web_support import TAB
    tab = "tab-of-the-operator"

    async def steps(ws_t, recv_t):
        assert (await recv_t("hello"))["control"]
        await ws_t.send_json({"type": "release"})       # control free: the operator's tab takes it
        await recv_t("roles")

    ws_session(served, steps)

    async def main():
        async with aiohttp.ClientSession() as http:
            async def page(key=None):
                url = f"{served.base}/ws?token={served.token}" + (f"&key={key}" if key else "")
                ws = await http.ws_connect(url, headers={"Origin": served.base})

                async def recv(kind):
                    while True:
                        m = await asyncio.wait_for(ws.receive(), 60)
                        if m.type != aiohttp.WSMsgType.TEXT:
                            return {"type": "closed", "code": m.data}
                        msg = json.loads(m.data)
                        if msg["type"] == kind:
                            return msg
                return ws, recv

            op, recv_op = await page(tab)
            hello = await recv_op("hello")
            assert hello["control"] and hello["key"] == tab
            name = hello["you"]
            await op.send_json({"type": "run", "text": "print 31.5"})
            while not any(line[1] == "31.5" for line in (await recv_op("log"))["lines"]):
                pass
            watcher, recv_w = await page()
            hw = await recv_w("hello")
            assert not hw["control"] and hw["roles"]["operator"] == name
            await op.close()                                # the operator's page goes away
            roles = await recv_w("roles")
            assert roles == {"type": "roles", "operator": name, "operator_id": None, "away": True}
            newcomer, recv_n = await page()                 # a new page watches, all the same
            hn = await recv_n("hello")
            assert not hn["control"] and hn["roles"]["away"]
            await newcomer.send_json({"type": "run", "text": "print 1"})
            assert "watches" in (await recv_n("refused"))["why"]
            await newcomer.close()
            op, recv_op = await page(tab)                   # the operator's tab, reloaded
            back = await recv_op("hello")
            assert back["control"] and back["you"] == name and back["roles"]["away"] is False
            assert ["echo", "* print 31.5"] in back["log"] and ["", "31.5"] in back["log"]
            roles = await recv_w("roles")
            assert roles["operator"] == name and not roles["away"]
            await watcher.send_json({"type": "take"})
            assert "must release it first" in (await recv_w("refused"))["why"]
            # The same tab again while its old socket is open (a tablet awake again before the
            # server saw it sleep): the old socket is closed, the new one controls.
            again, recv_a = await page(tab)
            assert (await recv_a("hello"))["control"]
            assert (await recv_op("nothing"))["code"] == 4001
            roles = await recv_w("roles")               # no blip: the operator all along
            assert roles["operator"] == name and not roles["away"]
            await again.close()                             # away again: a watcher may take it
            assert (await recv_w("roles"))["away"]
            await watcher.send_json({"type": "take"})
            roles = await recv_w("roles")
            assert roles["operator"] == hw["you"] and not roles["away"]
            while not any("takes control" in line[1] for line in (await recv_w("log"))["lines"]):
                pass
            op, recv_op = await page(tab)                   # the operator's tab now watches
            assert not (await recv_op("hello"))["control"]
            await op.close()
            await watcher.send_json({"type": "release"})
            await recv_w("roles")
            await watcher.close()
    asyncio.run(main())
    assert TAB != tab

    async def hello(ws, receive):
        return await receive("hello")

    async def back(ws, receive):
        got = await receive("hello")
        await ws.send_json({"type": "release"})
        return got
    assert ws_session(served, hello)["control"]      # the tests' tab controls, and goes away
    for key in ("%C3%A9t%C3%A9", "x" * 300):          # a key that is not one: a new tab's
        got = ws_session(served, hello, key=key)
        assert not got["control"] and got["roles"]["away"] and len(got["key"]) == 16
    assert ws_session(served, back)["control"]

def test_completion_and_the_check_of_the_line_as_the_session_stands(served):
    async def steps(ws, receive):
        await receive("hello")
        await ws.send_json({"type": "complete", "id": 1, "text": "a:constr"})
        got = await receive("complete")
        assert got["word"] == "constr" and [i["label"] for i in got["items"]] == ["construct"]
        await ws.send_json({"type": "check", "id": 2, "text": "new x\nnwe bracket"})
        got = await receive("check")
        [p] = got["problems"]
        assert (p["line"], p["col"]) == (2, 1) and "did you mean new?" in p["hint"]
        await ws.send_json({"type": "check", "id": 3, "text": "b:↑"})   # B: is empty
        assert [p["line"] for p in (await receive("check"))["problems"]] == [1]
        await ws.send_json({"type": "run", "text": "b:←v 1 2 3"})
        await ws.send_json({"type": "check", "id": 4, "text": "b:↑"})   # checked before it ran?
        while True:
            r = await receive("regions")
            if not r["status"]["busy"]:
                break
        await ws.send_json({"type": "check", "id": 5, "text": "b:↑; magn"})
        got = await receive("check")
        assert got["id"] == 5 and len(got["problems"]) == 1    # a vector was popped: magn has none
        await ws.send_json({"type": "check", "id": 6, "text": "b:magn"})
        assert (await receive("check"))["problems"] == []       # B: holds a vector now
        await ws.send_json({"type": "run", "text": "b:↑"})
        await ws.send_json({"type": "release"})
        return True
    assert ws_session(served, steps)


def test_downloads_of_the_structure_at_n(served):
    async def steps(ws, receive):
        await receive("hello")
        await ws.send_json({"type": "run", "text": "new beam; |beam←t 0 0 0 1 2 3"})
        while True:
            r = await receive("regions")
            if not r["status"]["busy"] and any("BEAM" in t["text"] for t in r["tree"]):
                break
        await ws.send_json({"type": "release"})
        return True
    ws_session(served, steps)
    t = "?token=" + served.token
    status, body, headers = _get(served.base + "/download/al" + t)
    assert status == 200 and b"BEAM" in body and 'filename="beam.al"' in headers["Content-Disposition"]
    status, body, _ = _get(served.base + "/download/model" + t)
    assert status == 200 and "BEAM" in json.dumps(json.loads(body)).upper()
    for fmt in ("sdf", "urdf", "directives"):
        status, body, _ = _get(served.base + f"/download/{fmt}" + t)
        assert status == 200 and b"beam" in body.lower(), fmt
    status, body, headers = _get(served.base + "/download/tf" + t)
    assert status == 200 and headers["Content-Type"] == "application/zip"
    assert any(n.endswith(".yaml") or n.endswith(".mcap") or n.endswith(".db3")
               for n in zipfile.ZipFile(io.BytesIO(body)).namelist())
    assert _get(served.base + "/download/nothing" + t)[0] == 404


def test_the_journal_and_resume(tmp_path):
    journal = tmp_path / "j.ptr"
    first = Served("--no-arm", "--journal", str(journal), cwd=tmp_path)
    try:
        async def steps(ws, receive):
            await receive("hello")
            await ws.send_json({"type": "run", "text": "new plate; a:←2; nwe x"})
            while not any("did you mean new?" in line[1] for line in (await receive("log"))["lines"]):
                pass
            return True
        ws_session(first, steps)
    finally:
        assert first.close() == 0
    text = journal.read_text()
    assert "new plate\na:←2\n" in text and "nwe" not in text
    again = Served("--no-arm", "--resume", str(journal), cwd=tmp_path)
    try:
        async def resumed(ws, receive):
            return await receive("hello")
        hello = ws_session(again, resumed)
    finally:
        again.close()
    assert any("2 statements replayed" in line[1] for line in hello["log"])
    assert any("PLATE" in t["text"] for t in hello["regions"]["tree"])
    assert hello["regions"]["arith"][0].split()[-1] == "2"


def test_a_script_runs_first_and_host_warns(tmp_path):
    script = tmp_path / "first.ptr"
    script.write_text("new bracket\nprint 7\n", encoding="utf-8")
    s = Served("--no-arm", "--host", "127.0.0.3", str(script), cwd=tmp_path)
    try:
        assert s.url.startswith("http://127.0.0.3:")

        async def steps(ws, receive):
            hello = await receive("hello")
            lines = [line[1] for line in hello["log"]]
            while "7" not in lines:
                lines += [line[1] for line in (await receive("log"))["lines"]]
            return True
        assert ws_session(s, steps)
    finally:
        s.close()
    assert "warning: listening on 127.0.0.3" in "".join(s.stderr)


def test_without_aiohttp_ptr_serve_names_the_pip_command():
    code = ("import sys; sys.modules['aiohttp'] = None; from pointing.runtime.cli import main; "
            "sys.exit(main(['serve', '--no-arm']))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "pip install 'pointing[web]'" in r.stderr


def test_the_cameras_panel_is_listed_when_the_session_has_cameras(tmp_path):
    """The vision extension is not built yet: a session that reports cameras (``cameras`` and
    ``camera_png``) gets them in the page's hello and served as images."""
    from aiohttp.test_utils import TestClient, TestServer

    from pointing.runtime.repl.core import ReplCore
    from pointing.runtime.session import Session
    from pointing.runtime.web.pendant import Pendant
    from pointing.runtime.web.server import make_app
    from concurrent.futures import ThreadPoolExecutor

    png = b"\x89PNG\r\n\x1a\nfake"

    async def main():
        session = Session(arm=None)
        session.cameras = {"cam1": object()}
        session.camera_png = lambda name: png
        pool = ThreadPoolExecutor(1)
        pendant = Pendant(ReplCore(session), pool, asyncio.get_running_loop())
        port = {"port": 0}
        async with TestClient(TestServer(make_app(pendant, "t" * 32, port))) as client:
            port["port"] = client.port
            r = await client.get("/camera/cam1?token=" + "t" * 32)
            assert r.status == 200 and await r.read() == png
            r = await client.get("/camera/nope?token=" + "t" * 32)
            assert r.status == 404
            ws = await client.ws_connect("/ws?token=" + "t" * 32,
                                         headers={"Origin": f"http://127.0.0.1:{client.port}"})
            hello = json.loads((await ws.receive()).data)
            await ws.close()
        pool.shutdown()
        return hello
    hello = asyncio.run(main())
    assert hello["cameras"] == ["cam1"]


def test_the_command_lines_of_docs_web_md_are_ptr_serve_s():
    """Each ``ptr serve …`` line docs/web.md shows is one the command line takes (the tests
    above run --no-arm, --port, --host, --journal, --resume and a first script; the browser's
    run --view and --robot franka:ADDRESS)."""
    import re
    import shlex
    from pathlib import Path

    from pointing.runtime.cli import _parser
    text = (Path(__file__).resolve().parent.parent / "docs" / "web.md").read_text(encoding="utf-8")
    lines = [m.group(1) for m in re.finditer(r"^(ptr serve(?: [^#\n]*)?)(?:#.*)?$", text, re.M)]
    assert len(lines) >= 8
    seen = set()
    for line in lines:
        args = _parser("serve").parse_args(shlex.split(line)[1:])
        assert args.command == "serve"
        seen |= {k for k, v in vars(args).items() if v not in (None, False, [])}
    assert {"file", "view", "arm", "robot", "resume", "no_arm", "port", "host"} <= seen


def test_quit_on_the_page_asks_first_when_there_are_unsaved_changes(tmp_path):
    s = Served("--no-arm", "--journal", str(tmp_path / "j.ptr"), cwd=tmp_path)
    try:
        async def steps(ws, receive):
            await receive("hello")
            await ws.send_json({"type": "run", "text": "new plate"})
            await ws.send_json({"type": "run", "text": "quit"})
            q = (await receive("question"))["question"]
            assert q["kind"] == "quit" and "Unsaved changes" in q["text"]
            await ws.send_json({"type": "answer", "go": False})
            while not any(line[1] == "(staying)" for line in (await receive("log"))["lines"]):
                pass
            await ws.send_json({"type": "run", "text": "quit"})
            assert (await receive("question"))["question"]["kind"] == "quit"
            await ws.send_json({"type": "answer", "go": True})
            while (await ws.receive()).type.name not in ("CLOSE", "CLOSED", "CLOSING"):
                pass
            return True
        assert ws_session(s, steps)
        assert s.proc.wait(120) == 0
    finally:
        s.close()
    assert "new plate\n" in (tmp_path / "j.ptr").read_text()


def test_help_on_the_page_says_the_view_is_on_the_page_not_meshcats_own_address():
    from concurrent.futures import ThreadPoolExecutor
    from pointing.runtime.repl.core import ReplCore
    from pointing.runtime.repl.help import help_text
    from pointing.runtime.session import Session
    from pointing.runtime.web.pendant import Pendant
    meshcat = "http://127.0.0.1:7000"
    assert f"The 3-D view is at {meshcat}" in help_text(view_url=meshcat)   # the terminal's
    session = Session(arm=None)
    session.view_url = meshcat
    loop = asyncio.new_event_loop()
    try:
        with ThreadPoolExecutor(1) as pool:
            pendant = Pendant(ReplCore(session), pool, loop)
            assert pendant._command("help", "") is False
            loop.run_until_complete(asyncio.sleep(0))
    finally:
        loop.close()
    text = "\n".join(line for _, line in pendant.log)
    assert text.startswith("Commands (help WORD tells more")
    assert "shown on this page (3-D VIEW); on its own it is at /view/ of this server" in text
    assert meshcat not in text


def test_a_watcher_sees_the_quit_question_and_cannot_answer_it(tmp_path):
    s = Served("--no-arm", "--journal", str(tmp_path / "j.ptr"), cwd=tmp_path)
    try:
        async def steps(ws_a, recv_a):
            import aiohttp
            await recv_a("hello")
            async with aiohttp.ClientSession() as http:
                async with http.ws_connect(f"{s.base}/ws?token={s.token}",
                                           headers={"Origin": s.base}) as ws_b:
                    recv_b = receiver(ws_b, 60)
                    assert not (await recv_b("hello"))["control"]
                    await ws_a.send_json({"type": "run", "text": "new plate"})
                    await ws_a.send_json({"type": "run", "text": "quit"})
                    q = (await recv_b("question"))["question"]     # the watcher sees it too
                    assert q["kind"] == "quit" and "Unsaved changes" in q["text"]
                    await ws_b.send_json({"type": "answer", "go": True})
                    assert "this page watches" in (await recv_b("refused"))["why"]
                    await ws_a.send_json({"type": "answer", "go": False})
                    assert (await recv_b("question"))["question"] is None   # gone on both
                    while not any(line[1] == "(staying)" for line in (await recv_b("log"))["lines"]):
                        pass
                    await ws_a.send_json({"type": "run", "text": "print 7"})   # still running
                    while not any(line[1] == "7" for line in (await recv_a("log"))["lines"]):
                        pass
            return True
        assert ws_session(s, steps)
        assert s.proc.poll() is None           # the watcher's "go" did not end the session
    finally:
        s.close()
