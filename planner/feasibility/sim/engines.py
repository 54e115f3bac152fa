"""Which physics engine runs a simulated trial, and how one is built.

Two engines run the same trials through the same run loop
(:func:`planner.feasibility.sim.driver.run_strategy`), policy runtime and outcome tests:
MuJoCo (:class:`planner.feasibility.sim.driver.Driver`, the extra ``sim``) and Drake
(:class:`planner.feasibility.sim.drake.engine.DrakeEngine`, the extra ``drake``).  A
strategy that inserts in both is evidence that no one contact model or solver gives.
"""

from __future__ import annotations

import enum

from contacts.errors import InputError


class Engine(enum.StrEnum):
    """A physics engine of the simulated trials."""

    MUJOCO = "mujoco"
    DRAKE = "drake"

    @property
    def title(self) -> str:
        return _ABOUT[self.value][0]

    @property
    def extra(self) -> str:
        return _ABOUT[self.value][1]


# engine -> (its name in words, the package extra that installs it, the module it imports)
_ABOUT = {"mujoco": ("MuJoCo", "sim", "mujoco"), "drake": ("Drake", "drake", "pydrake")}


class EngineChoice(enum.StrEnum):
    """What ``--engine`` asks for: one engine, or both on the same starts (MuJoCo runs every
    strategy, Drake the planner's strategy beside it)."""

    MUJOCO = "mujoco"
    DRAKE = "drake"
    BOTH = "both"

    @property
    def engines(self) -> tuple[Engine, ...]:
        """The primary engine first, then the second one if any."""
        return (Engine.MUJOCO, Engine.DRAKE) if self is EngineChoice.BOTH else (Engine(self.value),)

    def require(self, option: str = "--engine") -> None:
        """Refuse, in one line, a choice whose engines' extras are not all installed."""
        for engine in self.engines:
            require(engine, option)


def require(engine: Engine, option: str = "--engine") -> None:
    """Refuse, in one line, an engine whose extra is not installed."""
    try:
        __import__(_ABOUT[engine.value][2])
    except ImportError:
        raise InputError(option, engine.value,
                         f"needs the optional extra: pip install .[{engine.extra}]") from None


def make_engine(engine: Engine, geom, settings):
    """A new engine of kind ``engine`` on ``geom`` (SI) under ``settings``."""
    if engine is Engine.DRAKE:
        from planner.feasibility.sim.drake.engine import DrakeEngine

        return DrakeEngine(geom, settings)
    from planner.feasibility.sim.driver import Driver

    return Driver(geom, settings)
