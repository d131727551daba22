"""The checker phase: AST + robot manifest -> checked Program (or every diagnostic)."""

from .checker import Analysis, analyze, analyze_modules, check_file, check_source, read_source
from .program import Definition, Program, SkillInfo, Task

__all__ = ["analyze", "analyze_modules", "check_file", "check_source", "read_source", "Analysis",
           "Definition", "Program", "SkillInfo", "Task"]
