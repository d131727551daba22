"""The command-line flag of every option a library error can name (:attr:`HslError.options`).

Library code says what is wrong in its own terms and names the option that would change the
outcome; only the command line knows the flag that sets it, and adds it here, in one place.
"""

from __future__ import annotations

from ..errors import HslError, HslRuntimeError

# option (a library parameter or hsl.interp.RunOptions field) -> the flag that sets it
FLAGS = {
    "teacher": "--teacher NAME or --policy FILE",
    "max_steps": "--max-steps N",
    "max_depth": "--max-depth N",
    "learned_all": "--learned all",
    "robot_dir": "--robot DIR",
    "render": "--render FILE",
    "program": "--program FILE",
    "token": "--token TOKEN",
    "server": "--server URL",
    "frames": "--no-frames",
    "skill": "--skill NAME",
    "action": "--action NAME",
    "data": "--data DIR",
    "report_only": "without --report-only",
    "runs": "--runs NAME[,NAME]",
    "suggest": "--suggest TEACHER",
    "port": "--port N",
    "viewer": "--viewer",
}


def flags(options: tuple[str, ...] | str | None) -> str:
    """The flags of ``options``, as a message says them ("" for none)."""
    opts = (options,) if isinstance(options, str) else tuple(options or ())
    return " and ".join(FLAGS[o] for o in opts if o in FLAGS)


def with_flags(e: HslError) -> HslError:
    """``e`` with the flags of its options added: to its hint (a runtime error's), else to its
    message.  Adding them twice adds nothing."""
    said = flags(e.options)
    if not said:
        return e
    if isinstance(e, HslRuntimeError) and e.hint:
        if said not in e.hint:
            e.hint = f"{e.hint} ({said})"
    elif said not in e.message:
        e.message = f"{e.message} ({said})"
    return e
