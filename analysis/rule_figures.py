"""Figures 3.3-3.7 and D.1-D.3: segmentation and rule dependency plots, drawn from ``rules.h5`` only."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

from analysis import style
from pastil.dataset import read_study

MAX_SCHEMA_VERSION = 1
_COLOURS = ["tab:red", "tab:green", "tab:blue", "lightgrey", "black"]


def _read(path: Path) -> tuple[dict[str, np.ndarray], dict]:
    study = read_study(path, MAX_SCHEMA_VERSION)
    return study.arrays, study.config


def _names(config: dict) -> dict[int, str]:
    return {int(k): v for k, v in config["segment_names"].items()}


def _shade(ax, d, names):
    corr_cm = d["corr_m"] * 100
    for code in np.unique(d["segment"]):
        inside = d["segment"] == code
        ax.fill_between(corr_cm, 0, 1, where=inside, transform=ax.get_xaxis_transform(),
                        color=_COLOURS[code], alpha=0.12, linewidth=0, label=names[int(code)])
    for x, label in ((float(d["ref_m"]), "ξ_ref"), (float(d["nc_m"]), "ξ_nc")):
        ax.axvline(x * 100, color="k", lw=0.8, ls="--")
        ax.text(x * 100, 1.01, label, transform=ax.get_xaxis_transform(), ha="center", fontsize="small")


def _dependency(d, names, dK, dP, title):
    fig, axes = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    corr_cm = d["corr_m"] * 100
    for ax, y, label in ((axes[0], dK, "ΔK [N/m]"), (axes[1], dP * 100, "ΔP [cm]")):
        _shade(ax, d, names)
        ax.plot(corr_cm, y, color="k")
        ax.set_ylabel(label)
    axes[1].set_xlabel("ξ_corr [cm] (ξ_ref = 0)")
    axes[0].legend(fontsize="small", ncol=4, loc="lower left")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _ha_figure(path: Path, out_dir: Path, previous: str, name: str) -> list[Path]:
    style.setup()
    d, config = _read(path)
    names = _names(config)
    row = [names[int(c)] for c in d["previous_codes"]].index(previous)
    fig = _dependency(d, names, d["ha_dK"][row], d["ha_dP"][row], f"HA-PASTIL, previous correction {previous}")
    return style.save(fig, out_dir, name)


def fig_3_3(path: Path, out_dir: Path) -> list[Path]:
    """Fig. 3.3: segment of a correction against where the execution and the correction lie, relative to ξ_ref."""
    style.setup()
    d, config = _read(path)
    names = _names(config)
    axis = d["axis_m"] * 100
    fig, ax = plt.subplots(figsize=(5, 4.2))
    ax.pcolormesh(axis, axis, d["segment_map"], cmap=ListedColormap(_COLOURS), vmin=-0.5, vmax=4.5, shading="nearest")
    for code in np.unique(d["segment_map"]):
        ax.plot([], [], "s", color=_COLOURS[code], label=names[int(code)])
    ax.set_xlabel("ξ_nc − ξ_ref [cm]")
    ax.set_ylabel("ξ_corr − ξ_ref [cm]")
    ax.legend(fontsize="small", loc="upper left")
    ax.set_title("Segmentation of the correction space")
    fig.tight_layout()
    return style.save(fig, out_dir, "fig_3_3")


def fig_3_4(path: Path, out_dir: Path) -> list[Path]:
    """Fig. 3.4: one correction in each segment over time."""
    style.setup()
    d, config = _read(path)
    names = _names(config)
    fig, axes = plt.subplots(1, 3, figsize=(9, 3), sharey=True)
    for ax, corr, seg in zip(axes, d["example_corr"], d["example_segment"]):
        ax.plot(d["example_t"], d["example_ref"] * 100, label="ξ_ref")
        ax.plot(d["example_t"], d["example_nc"] * 100, label="ξ_nc")
        ax.plot(d["example_t"], corr * 100, label="ξ_corr")
        ax.set_title(names[int(np.bincount(seg).argmax())])
        ax.set_xlabel("normalised time")
    axes[0].set_ylabel("ξ [cm]")
    axes[0].legend(fontsize="small")
    fig.tight_layout()
    return style.save(fig, out_dir, "fig_3_4")


def fig_3_5(path: Path, out_dir: Path) -> list[Path]:
    """Fig. 3.5: PASTIL's rules (Table 3.1) against where the correction lands."""
    style.setup()
    d, config = _read(path)
    return style.save(_dependency(d, _names(config), d["pastil_dK"], d["pastil_dP"], "PASTIL"), out_dir, "fig_3_5")


def fig_3_6(path: Path, out_dir: Path) -> list[Path]:
    """Fig. 3.6: HA-PASTIL after an Away correction."""
    return _ha_figure(path, out_dir, "Away", "fig_3_6")


def fig_3_7(path: Path, out_dir: Path) -> list[Path]:
    """Fig. 3.7: HA-PASTIL after a Beyond correction."""
    return _ha_figure(path, out_dir, "Beyond", "fig_3_7")


def fig_D_1(path: Path, out_dir: Path) -> list[Path]:
    """Fig. D.1: HA-PASTIL after a Towards correction."""
    return _ha_figure(path, out_dir, "Towards", "fig_D_1")


def fig_D_2(path: Path, out_dir: Path) -> list[Path]:
    """Fig. D.2: HA-PASTIL after no correction (None)."""
    return _ha_figure(path, out_dir, "None", "fig_D_2")


def fig_D_3(path: Path, out_dir: Path) -> list[Path]:
    """Fig. D.3: HA-PASTIL in the first round (Uninitialized)."""
    return _ha_figure(path, out_dir, "Uninitialized", "fig_D_3")
