"""The run phase: an explicit call stack driving coded, teacher and learned bodies."""

from .bodies import Bodies, CodedBody, choose_bodies
from .machine import Episode, RunOptions, run_episode

__all__ = ["Bodies", "CodedBody", "choose_bodies", "Episode", "RunOptions", "run_episode"]
