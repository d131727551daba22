"""The gym robot kind: any gymnasium environment as an hsl robot (docs/robots.md)."""

from .adapter import GymRobot as Robot
from .spaces import describe

__all__ = ["Robot", "describe"]
