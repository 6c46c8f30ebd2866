"""Skills: the Skill protocol, one module per skill, SkillEnv, training and the library."""

from skillchain.skills import carry as _carry  # noqa: F401  (registers the skill)
from skillchain.skills import close as _close  # noqa: F401
from skillchain.skills import fill as _fill  # noqa: F401
from skillchain.skills import grasp as _grasp  # noqa: F401
from skillchain.skills import hinge as _hinge  # noqa: F401
from skillchain.skills import lift as _lift  # noqa: F401
from skillchain.skills import open as _open  # noqa: F401
from skillchain.skills import place as _place  # noqa: F401
from skillchain.skills import pour as _pour  # noqa: F401
from skillchain.skills import reach as _reach  # noqa: F401
from skillchain.skills.base import SKILLS, GoalSkill, Skill

__all__ = ["SKILLS", "GoalSkill", "Skill"]
