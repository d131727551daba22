"""The checker phase: AST + robot manifest -> checked Program (or every diagnostic)."""

from .checker import analyze, check_file, check_source, read_source
from .program import Program, SkillInfo, Task

__all__ = ["analyze", "check_file", "check_source", "read_source", "Program", "SkillInfo", "Task"]
