"""What a simulated appendix study runs under: an engine, and a profile's control law and robot.

The thesis ran its appendix studies with its own controller (K_M = I, no spring cap) on its robot model; ours run
under our law by default. A :class:`StudySetup` names both choices once, and every study that simulates the arm
(:data:`pastil.studies.SIMULATED`) builds its worlds and its controller from it, so that a study is run under
either profile and its file says which.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from pastil.config.profiles import check_profile, profile_overrides
from pastil.sim.engines import DEFAULT_ENGINE, check_engine, world_class
from pastil.sim.impedance import ControllerConfig
from pastil.sim.protocol import World

#: The default profile: the studies as they always ran, under our controller on the bundled robot.
DEFAULT_PROFILE = "default"
#: Of a profile's departures, the keys that reach a study: its control law and robot. The others have nothing to
#: act on in a study (the learners' rates, Lift's demonstration, the task bodies' friction: a study has no box).
STUDY_KEYS = ("controller.", "robot_model")


@dataclass(frozen=True)
class StudySetup:
    """The engine and the profile an appendix study simulates the arm under.

    Attributes
    ----------
    engine : str
        The physics engine (:data:`pastil.sim.engines.ENGINES`).
    profile : str
        The profile (:data:`pastil.config.profiles.PROFILES`) whose control law (``controller.*``: the closed-loop
        inertia, the spring cap) and robot model the study takes; its own limits (when an execution counts as
        unstable) stay the study's.
    """

    engine: str = DEFAULT_ENGINE
    profile: str = DEFAULT_PROFILE

    def __post_init__(self):
        check_engine(self.engine)
        check_profile(self.profile)

    @property
    def _overrides(self) -> dict:
        # no task and no learner: the departures of every task and learner alike
        return {key: value for key, value in profile_overrides(self.profile, "", "").items()
                if key.startswith(STUDY_KEYS)}

    @property
    def robot_model(self) -> str:
        """The robot model of the profile (the bundled URDF for ours)."""
        return self._overrides.get("robot_model", "bundled")

    def controller(self, limits: ControllerConfig = ControllerConfig()) -> ControllerConfig:
        """The study's controller ``limits`` under the profile's law: its ``controller.*`` departures applied."""
        law = {key.split(".", 1)[1]: value for key, value in self._overrides.items() if key.startswith("controller.")}
        return dataclasses.replace(limits, **law)

    def world(self, **kwargs) -> World:
        """A fresh world of the engine with the profile's robot (``kwargs``: the world's own, e.g. ``window``)."""
        return world_class(self.engine)(robot_model=self.robot_model, **kwargs)

    @property
    def provenance(self) -> dict[str, str]:
        """What a study file's configuration records of the setup."""
        return {"engine": self.engine, "profile": self.profile}
