"""The GUI on a machine without a display: one line and a non-zero exit within seconds, never PyBullet's hang."""

import shutil
import subprocess
import time

import pytest

from pastil.cli import main
from pastil.errors import NoDisplayError
from pastil.sim.world import World, display_problem


@pytest.mark.parametrize("display", [None, ":4242"])  # unset, and a display no server answers
def test_without_a_display_the_gui_is_refused_at_once_in_one_line(display, monkeypatch, tmp_path, capsys):
    if display is None:
        monkeypatch.delenv("DISPLAY", raising=False)
    else:
        monkeypatch.setenv("DISPLAY", display)
    assert display_problem() is not None
    with pytest.raises(NoDisplayError, match="no display for --gui"):
        World(gui=True)
    start = time.monotonic()
    assert main(["run", "push", "--rounds", "1", "--gui", "--out", str(tmp_path)]) == 1
    assert time.monotonic() - start < 10.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no display for --gui" in err and "Traceback" not in err
    assert not list(tmp_path.glob("*.h5"))


@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="needs Debian's xvfb for a display")
def test_with_a_display_the_check_passes(monkeypatch):
    server = subprocess.Popen(["Xvfb", ":4343", "-screen", "0", "640x480x24"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        monkeypatch.setenv("DISPLAY", ":4343")
        deadline = time.monotonic() + 10.0
        while display_problem() is not None and time.monotonic() < deadline:
            time.sleep(0.1)  # the server takes a moment to listen
        assert display_problem() is None
    finally:
        server.terminate()
        server.wait(timeout=10)
