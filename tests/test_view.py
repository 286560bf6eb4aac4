"""The 3-D view: Drake's Meshcat, served on localhost."""
import urllib.request

from pointing.runtime.session import Session


def test_view_serves_the_workcell_on_localhost():
    s = Session(view=True, out=lambda t: None)
    assert s.view_url.startswith("http://localhost:")
    with urllib.request.urlopen(s.view_url, timeout=10) as r:
        assert r.status == 200
        assert b"meshcat" in r.read().lower()
    s.run_text("hand touch bracket; record")  # motions redraw; nothing breaks
    assert len(s.stacks["A"]) == 1
