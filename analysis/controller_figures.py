"""Figures of the controller studies (thesis Appendices B and C), drawn from their HDF5 files only."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from analysis import style
from pastil.dataset import read_study
from pastil.sim.engines import DEFAULT_ENGINE

MAX_SCHEMA_VERSION = 1


def _read(path: Path) -> dict[str, np.ndarray]:
    return read_study(path, MAX_SCHEMA_VERSION).arrays


def setup_note(path: Path) -> str:
    """What a figure's title adds to say which engine and profile drew it: nothing for the reference engine under
    our profile (so that those figures stay as they were), else e.g. `` (engine: mujoco)``, `` (profile: thesis)``
    or `` (engine: mujoco, profile: thesis)``."""
    study = read_study(path, MAX_SCHEMA_VERSION)
    parts = [f"{name}: {value}" for name, value, own in (("engine", study.engine, DEFAULT_ENGINE),
                                                           ("profile", study.profile, "default")) if value != own]
    return f" ({', '.join(parts)})" if parts else ""


def _six_panels(title: str):
    fig, axes = plt.subplots(2, 3, figsize=(9, 5), sharex=True)
    fig.suptitle(title)
    return fig, axes.ravel()


def fig_B_1(path: Path, out_dir: Path) -> list[Path]:
    """Fig. B.1: per-DOF variance over time of the repeated executions, with the size of the motion."""
    style.setup()
    d = _read(path)
    motion = np.ptp(d["reference"], axis=0)
    fig, axes = _six_panels(f"Variance over {d['pose'].shape[0]} executions of one trajectory{setup_note(path)}")
    for i, ax in enumerate(axes):
        ax.semilogy(d["t_s"], np.maximum(d["variance"][:, i], 1e-30))
        unit = "m²" if i < 3 else "rad²"
        ax.set_title(f"{style.DOF_NAMES[i]} (range of motion {motion[i]:.3g})")
        ax.set_ylabel(f"variance [{unit}]")
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    return style.save(fig, out_dir, "fig_B_1")


def fig_B_2(path: Path, out_dir: Path) -> list[Path]:
    """Fig. B.2: ξ_corr − ξ_nc for all six DOFs after a single impulse along X."""
    style.setup()
    d = _read(path)
    fig, axes = _six_panels(f"Extracted correction of a 500 N, 0.05 s push along X{setup_note(path)}")
    active = np.flatnonzero(np.abs(d["force_n"][:, 0]) > 0)
    for i, ax in enumerate(axes):
        ax.plot(d["t_s"], d["difference"][:, i])
        if active.size:
            ax.axvspan(d["t_s"][active[0]], d["t_s"][active[-1]] + 0.01, color="C3", alpha=0.3)
        ax.set_title(style.DOF_NAMES[i])
        ax.set_ylabel("ξ_corr − ξ_nc [" + ("m" if i < 3 else "rad") + "]")
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    return style.save(fig, out_dir, "fig_B_2")


def fig_B_3(path: Path, out_dir: Path) -> list[Path]:
    """Fig. B.3: reference, uncorrected and corrected trajectories with a PD oracle pulling to a point."""
    style.setup()
    d = _read(path)
    target = d["target_m"]
    fig, axes = plt.subplots(1, 4, figsize=(12, 3.2))
    if note := setup_note(path):  # the reference engine's figure under our profile has no title of its own
        fig.suptitle(f"A PD oracle pulling toward a point{note}")
    for i, ax in enumerate(axes[:3]):
        for key, label in (("xi_ref", "ξ_ref"), ("xi_nc", "ξ_nc"), ("xi_corr", "ξ_corr")):
            ax.plot(d["t_s"], d[key][:, i], label=label)
        ax.axhline(target[i], color="k", ls=":", lw=0.8)
        ax.set_title(style.DOF_NAMES[i])
        ax.set_xlabel("t [s]")
        ax.set_ylabel("[m]")
    axes[0].legend()
    axes[3].plot(d["t_s"], d["distance_nc_m"], label="ξ_nc")
    axes[3].plot(d["t_s"], d["distance_corr_m"], label="ξ_corr")
    axes[3].set_title(f"distance to target {np.round(target, 2).tolist()}")
    axes[3].set_xlabel("t [s]")
    axes[3].set_ylabel("[m]")
    axes[3].legend()
    fig.tight_layout()
    return style.save(fig, out_dir, "fig_B_3")


def displaceable(path: Path, pose: int, force_n: float, min_deviation_m: float = 0.01) -> list[tuple[float, float]]:
    """(stiffness, max deviation) of every stiffness that a push of ``force_n`` displaces by ≥ ``min_deviation_m``."""
    d = _read(path)
    sel = (d["pose"] == pose) & (d["force_n"] == force_n) & ~d["unstable"]
    return [(float(k), float(x)) for k, x in zip(d["stiffness_n_per_m"][sel], d["max_deviation_m"][sel])
            if x >= min_deviation_m]


def _fig_interaction(path: Path, out_dir: Path, pose: int, name: str) -> list[Path]:
    style.setup()
    d = _read(path)
    sel = d["pose"] == pose
    fig, ax = plt.subplots(figsize=(6, 4))
    for j, k in enumerate(np.unique(d["stiffness_n_per_m"][sel])):
        rows = sel & (d["stiffness_n_per_m"] == k)
        order = np.argsort(d["force_n"][rows])
        f, x = d["force_n"][rows][order], d["max_deviation_m"][rows][order]
        ax.plot(f, x, marker="o", ms=3, color=f"C{j % 10}", label=f"K = {k:g} N/m")
        bad = d["unstable"][rows][order]
        if bad.any():
            ax.plot(f[bad], np.zeros(bad.sum()), "x", color=f"C{j % 10}")
    for f_line, label in ((150.0, "safe 150 N"), (297.0, "human max 297 N")):
        ax.axvline(f_line, color="k", ls=":", lw=0.8)
        ax.text(f_line, ax.get_ylim()[1] * 0.95, label, rotation=90, va="top", ha="right", fontsize=7)
    pos = d["pose_position_m"][pose]
    ax.set_title(f"Pose {pose + 1}: control frame at {np.round(pos, 2).tolist()} m, push along −Z{setup_note(path)}")
    ax.set_xlabel("force [N]")
    ax.set_ylabel("maximum deviation [m]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return style.save(fig, out_dir, name)


def fig_C_3(path: Path, out_dir: Path) -> list[Path]:
    """Fig. C.3: maximum deviation vs force for each stiffness, first pose (x marks unstable trials)."""
    return _fig_interaction(path, out_dir, 0, "fig_C_3")


def fig_C_4(path: Path, out_dir: Path) -> list[Path]:
    """Fig. C.4: the same for the second pose."""
    return _fig_interaction(path, out_dir, 1, "fig_C_4")
