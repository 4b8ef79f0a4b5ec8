"""``pastil render``: replay an execution of a run file as an animation, with no display.

The run file's joint positions (logged since schema 3, :data:`pastil.dataset.JOINTS_SINCE_VERSION`) are set
kinematically, one frame per :data:`FRAME_PERIOD_S`, in a headless world built with the robot's visual meshes and
the task's scene; the moving bodies (the cube, the box) are put at their logged positions. Nothing is simulated:
the frames show what the run recorded. Only the bodies' positions are logged, not their orientations, so a cube
that turned while it was pushed is drawn at its logged position in its initial orientation.

PyBullet's TinyRenderer takes each frame through a camera of :meth:`pastil.sim.world.World.camera`, the one the
scene figures use (:mod:`pastil.studies.scenes`), aimed closer at each task's action (the task's own
``camera_view``, :func:`pastil.gui.views.task_view`, which the live GUI aims at too), and Pillow draws the overlays
in the same projection (:meth:`pastil.sim.world.Camera.pixels`; PyBullet's debug lines do not reach TinyRenderer's
images):

- the reference ξ_ref as a blue line, and the executed path so far in orange (drawn over the bodies);
- the teacher's force on the end effector, in a corrected execution, as a magenta arrow
  (:func:`pastil.gui.views.force_tips`), its magnitude in the caption;
- the stiffness as three axes through the end effector along world X, Y and Z, longer and redder the stiffer
  (:func:`pastil.gui.views.stiffness_axes`, the same as the live GUI's);
- a caption (task, learner, seed, execution, time) and a legend.

The animation is a GIF (Pillow), or an MP4 where the optional ``imageio-ffmpeg`` is installed.
"""

from __future__ import annotations

import io
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from pastil import config as cfgmod
from pastil._util.writing import write_file
from pastil.dataset import JOINTS_SINCE_VERSION, read_run, read_schema_version, read_task
from pastil.errors import ConfigError, DataFileError, MissingDependencyError, WriteError
from pastil.gui.views import (
    FORCE_RGB,
    PATH_RGB,
    REFERENCE_RGB,
    SOFT_RGB,
    STIFF_RGB,
    force_tips,
    stiffness_axes,
    task_view,
)
from pastil.io.provenance import ensure_writable
from pastil.policy import PolicyConfig
from pastil.sim.world import Camera, World
from pastil.tasks.base import Task

__all__ = ["EXECUTIONS", "FRAME_PERIOD_S", "Replay", "read_replay", "frames", "render", "default_output"]

#: What ``--execution`` names: a round's execution without (``nc``) or with (``corr``) the teacher, or the final one.
EXECUTIONS = ("nc", "corr", "final")
#: Time between frames, s: 10 frames a second (a whole number of the GIF format's 10 ms ticks), played in real time.
FRAME_PERIOD_S = 0.1
#: Size of one panel, pixels.
PANEL_WIDTH, PANEL_HEIGHT = 320, 240

@dataclass(frozen=True)
class Replay:
    """What one logged execution needs to be drawn again.

    Attributes
    ----------
    task : Task
        The run's task, configured as it ran (:func:`pastil.dataset.read_task`).
    learner : str
        Its registered name.
    seed : int
        The run's seed.
    label : str
        Which execution, e.g. ``"round 0, xi_nc"`` or ``"final, after 10 rounds"``.
    t_s : array, shape (T,)
        Time of each sample, s.
    q : array, shape (T, 9)
        Joint positions: seven arm joints (rad), two fingers (m).
    position_m : array, shape (T, 3)
        The executed end-effector position, m.
    reference_m : array, shape (T, 3)
        The reference's position, m.
    stiffness_n_per_m : array, shape (T, 3)
        Translational stiffness used, N/m.
    force_n : array, shape (T, 3), or None
        The teacher's force on the end effector (a corrected execution only), N.
    bodies : dict of str to array, shape (T, 3)
        Logged positions of the task's moving bodies, by scene name, m.
    draws : dict of str to float
        The execution's random draws (the scene is built with them).
    stiffness_bounds_n_per_m : (float, float)
        The run's stiffness bounds, which the axes' colours and lengths span.
    robot_model : str
        The simulated robot (:data:`pastil.sim.robot_model.ROBOT_MODELS`).
    """

    task: Task
    learner: str
    seed: int
    label: str
    t_s: np.ndarray
    q: np.ndarray
    position_m: np.ndarray
    reference_m: np.ndarray
    stiffness_n_per_m: np.ndarray
    force_n: np.ndarray | None
    bodies: dict[str, np.ndarray]
    draws: dict[str, float]
    stiffness_bounds_n_per_m: tuple[float, float]
    robot_model: str


def read_replay(path: str | Path, execution: str = "nc", round_index: int = 0) -> Replay:
    """One execution of a run file, for :func:`frames`.

    Parameters
    ----------
    path : path
        A run file of schema 3 or later.
    execution : {'nc', 'corr', 'final'}
        Round ``round_index``'s execution without or with the teacher, or the final one.
    round_index : int
        The round, from 0 (ignored for the final execution).

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`pastil.dataset.read_run`, and for a file without joint positions (older than schema 3).
    pastil.errors.ConfigError
        An unknown execution, or a round the run does not have.
    """
    if execution not in EXECUTIONS:
        raise ConfigError(f"unknown execution {execution!r}; expected one of: {', '.join(EXECUTIONS)}")
    version = read_schema_version(path)
    if version < JOINTS_SINCE_VERSION:
        raise DataFileError(f"{path}: a run file of schema {version}, which has no joint positions to replay (logged "
                            f"since schema {JOINTS_SINCE_VERSION}); run it again with this pastil to render it")
    run = read_run(path)
    if execution == "final":
        if run.final is None:
            raise DataFileError(f"{path}: the run has no final execution")
        n = len(run.rounds)
        rec, label = run.final, f"final, after {n} round{'' if n == 1 else 's'}"
        ex = rec
    else:
        if not 0 <= round_index < len(run.rounds):
            raise ConfigError(f"{path}: no round {round_index} in a run of {len(run.rounds)} rounds")
        label = f"round {round_index}, xi_{execution}"
        ex = getattr(run.rounds[round_index], execution)
    if ex.q is None:
        raise DataFileError(f"{path}: {label} has no joint positions to replay")
    policy = cfgmod.from_dict(PolicyConfig, run.config.get("policy", {}))
    return Replay(read_task(path), run.learner, run.seed, label, run.t_s, ex.q, ex.pose[:, :3], ex.reference[:, :3],
                  ex.stiffness, ex.teacher_force_n, ex.bodies, ex.draws,
                  (policy.stiffness_min_n_per_m, policy.stiffness_max_n_per_m),
                  str(run.config.get("robot_model", "bundled")))


def _frame_samples(t_s: np.ndarray) -> np.ndarray:
    """The samples shown, one per :data:`FRAME_PERIOD_S`, from the first."""
    period = float(t_s[1] - t_s[0]) if t_s.size > 1 else FRAME_PERIOD_S
    return np.arange(0, t_s.size, max(1, int(round(FRAME_PERIOD_S / period))))


def frames(replay: Replay, width: int = PANEL_WIDTH, height: int = PANEL_HEIGHT) -> list[Image.Image]:
    """The animation of one execution: a Pillow RGB image per :data:`FRAME_PERIOD_S`, overlays drawn.

    The task's scene is built from the execution's draws (its static bodies, e.g. the table, stay where it puts
    them); each frame sets the logged joint positions and the moving bodies' logged positions, then renders.
    """
    shown = _frame_samples(replay.t_s)
    with World(visuals=True, robot_model=replay.robot_model) as world:
        scene = replay.task.build(world, replay.draws)
        camera = world.camera(*task_view(replay.task.name), width, height)
        images = []
        for k in shown:
            world.reset_joints(replay.q[k])
            for name, xyz in replay.bodies.items():
                world.place_body(scene.bodies[name], xyz[k])
            images.append(world.image(camera))
    return _overlaid(replay, camera, shown, images)


def _overlaid(replay: Replay, camera: Camera, shown: np.ndarray, images: list[np.ndarray]) -> list[Image.Image]:
    """Draw the overlays of :func:`frames` on its rendered ``images`` (of samples ``shown``)."""
    font = ImageFont.load_default(size=11)
    reference = [tuple(p) for p in camera.pixels(replay.reference_m)]
    path = camera.pixels(replay.position_m)
    ends, colours = stiffness_axes(replay.position_m, replay.stiffness_n_per_m, replay.stiffness_bounds_n_per_m)
    ends_px = camera.pixels(ends.reshape(-1, 3)).reshape(*ends.shape[:3], 2)
    tips = magnitude = None
    if replay.force_n is not None:
        magnitude = np.linalg.norm(replay.force_n, axis=1)
        tips = camera.pixels(force_tips(replay.position_m, replay.force_n))
    title = f"{replay.task.name} / {replay.learner} / seed {replay.seed}"
    out = []
    for k, rgb in zip(shown, images):
        image = Image.fromarray(rgb)
        draw = ImageDraw.Draw(image, "RGBA")
        draw.line(reference, fill=REFERENCE_RGB, width=2)
        if k:
            draw.line([tuple(p) for p in path[: k + 1]], fill=PATH_RGB, width=2)
        for axis in range(3):
            draw.line([tuple(p) for p in ends_px[k, axis]], fill=tuple(int(c) for c in colours[k, axis]), width=3)
        if tips is not None:
            _arrow(draw, path[k], tips[k], FORCE_RGB)
        draw.rectangle((0, 0, camera.width, 29), fill=(255, 255, 255, 170))
        draw.text((4, 2), title, fill=(0, 0, 0), font=font)
        force = "" if magnitude is None else f"   F = {magnitude[k]:.1f} N"
        draw.text((4, 15), f"{replay.label}   t = {replay.t_s[k]:.1f} s{force}", fill=(0, 0, 0), font=font)
        _legend(draw, font, camera.width, camera.height, replay.stiffness_bounds_n_per_m, with_force=tips is not None)
        out.append(image)
    return out


def _arrow(draw, start, end, fill) -> None:
    """A line from ``start`` to ``end`` (pixels) with a head at ``end``, when it is long enough to see."""
    start, end = np.asarray(start), np.asarray(end)
    along = end - start
    length = float(np.hypot(*along))
    if length < 2.0:
        return
    draw.line([tuple(start), tuple(end)], fill=fill, width=3)
    unit = along / length
    head = min(8.0, length / 2)
    normal = np.array([-unit[1], unit[0]])
    base = end - head * unit
    draw.polygon([tuple(end), tuple(base + 0.5 * head * normal), tuple(base - 0.5 * head * normal)], fill=fill)


def _legend(draw, font, width: int, height: int, bounds: tuple[float, float], *, with_force: bool) -> None:
    """One line at the bottom: each overlay's name in its colour."""
    draw.rectangle((0, height - 15, width, height), fill=(255, 255, 255, 170))
    items = [("reference", REFERENCE_RGB), ("executed", PATH_RGB)]
    items += [("force", FORCE_RGB)] if with_force else []
    items += [(f"K {bounds[0]:g}", tuple(SOFT_RGB)), (f"- {bounds[1]:g} N/m", tuple(STIFF_RGB))]
    x = 4
    for text, fill in items:
        draw.text((x, height - 14), text, fill=tuple(int(c) for c in fill), font=font)
        x += draw.textlength(text, font=font) + 8


def default_output(path: str | Path, execution: str = "nc", round_index: int = 0, compare: bool = False) -> Path:
    """Where ``pastil render`` writes without ``--out``: beside the run file, ``<stem>_round003_nc.gif``,
    ``<stem>_final.gif``, or ``<stem>_compare.gif``."""
    path = Path(path)
    if compare:
        which = "compare" if round_index == 0 else f"round{round_index:03d}_compare"
    else:
        which = "final" if execution == "final" else f"round{round_index:03d}_{execution}"
    return path.with_name(f"{path.stem}_{which}.gif")


def render(path: str | Path, *, execution: str | None = None, round_index: int | None = None,
           compare: bool = False, out: str | Path | None = None) -> Path:
    """Replay one execution of a run file (or, with ``compare``, round ``round_index``'s ξ_nc beside the final
    execution) and write it as a GIF or MP4; return the file written.

    Parameters
    ----------
    path : path
        A run file of schema 3 or later.
    execution : {'nc', 'corr', 'final'}, optional
        Which execution (default ``nc``); not with ``compare``.
    round_index : int, optional
        The round of ``nc`` or ``corr``, and of the left panel of ``compare`` (default 0); not with ``final``.
    compare : bool
        Two panels side by side, the same number of frames (the shorter one holds its last frame).
    out : path, optional
        ``.gif`` or ``.mp4`` (needs ``imageio-ffmpeg``); default :func:`default_output`.

    Raises
    ------
    pastil.errors.DataFileError
        As :func:`read_replay`.
    pastil.errors.MissingDependencyError
        An MP4 without ``imageio-ffmpeg`` installed.
    pastil.errors.ConfigError
        Options that do not go together, an unknown suffix, a round the run does not have.
    """
    if compare and execution is not None:
        raise ConfigError("--compare shows a round's xi_nc beside the final execution; give no --execution with it")
    if execution == "final" and round_index is not None:
        raise ConfigError("--round names a round's execution (nc or corr); the final execution has none")
    execution, round_index = execution or "nc", 0 if round_index is None else round_index
    # everything that can be refused is, before the frames are rendered
    replays = [read_replay(path, "nc", round_index), read_replay(path, "final")] if compare else \
        [read_replay(path, execution, round_index)]
    out = Path(out) if out is not None else default_output(path, execution, round_index, compare)
    encode = _encoder(out)
    ensure_writable(out.parent)
    panels = [frames(replay) for replay in replays]
    n = max(map(len, panels))
    shown = [_side_by_side(row) for row in zip(*(p + p[-1:] * (n - len(p)) for p in panels))]
    # encoded in memory, written by the one writer of every file: no animation that looks complete but is not
    return write_file(out, encode(shown))


def _side_by_side(images: tuple) -> Image.Image:
    """The panels of one frame, left to right (one panel as it is)."""
    if len(images) == 1:
        return images[0]
    joined = Image.new("RGB", (sum(im.width for im in images), max(im.height for im in images)))
    x = 0
    for im in images:
        joined.paste(im, (x, 0))
        x += im.width
    return joined


def _encoder(out: Path):
    """The function encoding frames for ``out`` by its suffix, refusing at once what cannot be written."""
    suffix = out.suffix.lower()
    if suffix == ".gif":
        return _encode_gif
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401  (only checked here; imported where it encodes)
        except ImportError:
            raise MissingDependencyError("writing MP4 needs the optional imageio-ffmpeg (pip install imageio-ffmpeg); "
                                         "or write a .gif") from None
        return _encode_mp4
    raise ConfigError(f"cannot write {out}: expected a .gif or .mp4 file")


def _encode_gif(images: list[Image.Image]) -> bytes:
    # One adaptive palette per frame; looping forever, as a figure in a page is watched.
    encoded = io.BytesIO()
    images[0].save(encoded, format="GIF", save_all=True, append_images=images[1:],
                   duration=int(FRAME_PERIOD_S * 1000), loop=0, optimize=True)
    return encoded.getvalue()


def _encode_mp4(images: list[Image.Image]) -> bytes:
    import imageio_ffmpeg

    width, height = images[0].size
    # ffmpeg seeks back in an MP4 it writes, so it writes a file: a temporary one, whose bytes are then written
    with tempfile.TemporaryDirectory(prefix="pastil-render-") as folder:
        encoded = Path(folder) / "render.mp4"
        try:
            sink = imageio_ffmpeg.write_frames(str(encoded), (width, height), fps=1.0 / FRAME_PERIOD_S, quality=7)
            sink.send(None)  # start the encoder
            for image in images:
                sink.send(image.tobytes())
            sink.close()
        except (OSError, RuntimeError) as exc:  # ffmpeg failed (the temporary folder full, say): one line
            raise WriteError(encoded, f"the MP4 encoder failed ({type(exc).__name__})",
                             "the animation is not written") from None
        return encoded.read_bytes()
