"""The rendered scenes show what their tasks build (PyBullet's TinyRenderer, DIRECT mode)."""

import h5py
import numpy as np
import pytest

from analysis.figures import study_figures
from pastil.studies import scenes


@pytest.mark.slow
def test_reuse_view_shows_both_cubes_and_the_file_draws_every_figure(tmp_path):
    path = scenes.run(tmp_path, force=True)
    with h5py.File(path) as f:
        assert set(f) == set(scenes.VIEWS) and bool(f.attrs["complete"])
        image = f["fig_4_6"][()].astype(int)
    assert image.shape == (480, 640, 3)
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    green = np.mean((g > r + 50) & (g > b + 50))  # the +Y cube
    red = np.mean((r > g + 60) & (r > b + 60))  # the -Y cube
    assert green > 0.01 and red > 0.01
    figures = study_figures(path, tmp_path / "figures")
    assert {p.name for p in figures} == {f"{name}.{ext}" for name in scenes.VIEWS for ext in ("png", "pdf")}
