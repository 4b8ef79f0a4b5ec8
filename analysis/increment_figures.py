"""Figures A.1-A.5 (Appendix A, DMP weight increments), drawn from ``dmp-increments.h5`` only."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from analysis import style
from pastil.dataset import read_study

MAX_SCHEMA_VERSION = 1


def _read(path: Path) -> dict[str, dict[str, np.ndarray]]:
    """The study's trajectories (``simple``, ``realistic``, ``realistic_pydmps``), each a dict of arrays."""
    return read_study(path, MAX_SCHEMA_VERSION).groups


def _trajectories(d: dict, dofs: list[int], title: str):
    fig, axes = plt.subplots(1, len(dofs), figsize=(3.2 * len(dofs), 3.0), squeeze=False)
    for ax, i in zip(axes[0], dofs):
        ax.plot(d["t_s"], d["before"][:, i], label="before")
        ax.plot(d["t_s"], d["after"][:, i], label="after")
        ax.plot(d["t_s"], d["before"][:, i] + d["intended_dP"][:, i], ":", color="grey", label="before + ΔP")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{style.DOF_NAMES[i]} [m]")
    axes[0, 0].legend()
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _weights(d: dict, dofs: list[int], title: str):
    fig, axes = plt.subplots(2, 1, figsize=(6, 4.5), sharex=True)
    k = np.arange(d["w_p"].shape[0])
    for i in dofs:
        axes[0].plot(k, d["w_p"][:, i], ".-", label=style.DOF_NAMES[i])
        axes[1].plot(k, d["dw_p"][:, i], ".-", label=style.DOF_NAMES[i])
    axes[0].set_ylabel("w_p [m]")
    axes[1].set_ylabel("Δw_p [m]")
    axes[1].set_xlabel("feature")
    axes[0].legend()
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def fig_A_1(path: Path, out_dir: Path) -> list[Path]:
    """Fig. A.1: a simple trajectory before and after one weight increment."""
    style.setup()
    return style.save(_trajectories(_read(path)["simple"], [0], "Simple trajectory: one weight update"), out_dir,
                      "fig_A_1")


def fig_A_2(path: Path, out_dir: Path) -> list[Path]:
    """Fig. A.2: the simple trajectory's weights and the increment applied."""
    style.setup()
    return style.save(_weights(_read(path)["simple"], [0], "Simple trajectory: weights and update"), out_dir, "fig_A_2")


def fig_A_3(path: Path, out_dir: Path) -> list[Path]:
    """Fig. A.3: a task's initial demonstration (circle arc) before and after the increment, x, y, z."""
    style.setup()
    fig = _trajectories(_read(path)["realistic"], [0, 1, 2], "Circle-arc demonstration: one weight update")
    return style.save(fig, out_dir, "fig_A_3")


def fig_A_4(path: Path, out_dir: Path) -> list[Path]:
    """Fig. A.4: the circle arc's weights and the increment."""
    style.setup()
    fig = _weights(_read(path)["realistic"], [0, 1, 2], "Circle-arc demonstration: weights and update")
    return style.save(fig, out_dir, "fig_A_4")


def fig_A_5(path: Path, out_dir: Path) -> list[Path]:
    """Fig. A.5: after − before per DOF, against the intended ΔP and the attractor shift; pydmps mode beside.

    The pydmps panel is scaled to its differences (the intended ΔP runs off it): its raw increment moves each DOF
    by x (g − y0) φᵀΔw / (α_z β_z), far less than the intended ΔP.
    """
    style.setup()
    trajectories = _read(path)
    d, p = trajectories["realistic"], trajectories["realistic_pydmps"]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    panels = ((axes[0], d, "attractor shift (pastil)"), (axes[1], p, "raw Δw, x (g − y0) front term (pydmps)"))
    for ax, data, title in panels:
        ax.plot(data["t_s"], data["intended_dP"][:, 0] * 100, ":", color="grey", label="intended ΔP")
        ax.plot(data["t_s"], data["attractor_shift"][:, 0] * 100, "--", color="grey", label="attractor shift x")
        for i in range(3):
            ax.plot(data["t_s"], data["difference"][:, i] * 100, label=f"Δ{style.DOF_NAMES[i]}")
        ax.set_title(title)
        ax.set_xlabel("t [s]")
    axes[1].set_ylim(np.array([-1.2, 1.2]) * np.abs(p["difference"][:, :3]).max() * 100)
    axes[0].set_ylabel("after − before [cm]")
    axes[0].legend(fontsize="small")
    fig.suptitle("Difference between the updated and the initial trajectory")
    fig.tight_layout()
    return style.save(fig, out_dir, "fig_A_5")
