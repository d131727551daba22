"""GymRobot: drives a gymnasium environment through the robot protocol (hsl.robot.Robot)."""

from __future__ import annotations

import numpy as np

from hsl.errors import UsageError
from hsl.robot import ActionError, EpisodeEnd, load_object

from .spaces import OBSERVE, gym_section, import_envs, layout, make_env


class GymRobot:
    """One environment per task (made on first use); ``act`` is one ``env.step``.

    Episodes end as gymnasium says: once the environment terminates or truncates, the next
    action raises ``EpisodeEnd`` and hsl ends the episode there.  Success is the overlay's
    ``success``: ``info["is_success"]`` of the last step (default), or whether the episode
    terminated, or was truncated (survived its time limit) without terminating.
    """

    def __init__(self, manifest, render_mode: str | None = "rgb_array"):
        self.manifest = manifest
        self.gym = gym_section(dict(manifest.extra), manifest.path / "robot.yaml")
        import_envs(self.gym, manifest.path)
        self.render_mode = render_mode
        self.success_rule = self.gym.get("success", "is_success")
        self.envs: dict[str, tuple] = {}  # env id -> (env, layout)
        self.env = None
        self.layout = None
        self.task: str | None = None
        self._reset_state()

    def _reset_state(self) -> None:
        self.obs: tuple = ()
        self.info: dict = {}
        self.terminated = self.truncated = False
        self.n_steps = 0

    # ------------------------------------------------------------------ episode

    def _env_for(self, task: str):
        spec = self.gym["tasks"].get(task)
        if spec is None:
            raise UsageError(f"robot {self.manifest.name} has no task '{task}' "
                             f"(tasks: {', '.join(self.gym['tasks'])})")
        key = spec["env"] + repr(sorted((spec.get("kwargs") or {}).items()))
        if key not in self.envs:
            env = make_env(spec, render_mode=self.render_mode)
            lay, _ = layout(env, self.gym, self.manifest.path / "robot.yaml")
            action = self.manifest.actions[lay.action]
            if len(lay.args) != len(action.args) or len(lay.returns) != len(action.returns):
                raise UsageError(f"robot {self.manifest.name}: task {task}'s environment "
                                 f"{spec['env']} has other spaces than its first task's")
            self.envs[key] = (env, lay)
        return self.envs[key]

    def reset(self, task: str, seed: int | None = None) -> None:
        self.env, self.layout = self._env_for(task)
        self.task = task
        self._reset_state()
        obs, self.info = self.env.reset(seed=seed)
        self.obs = self.layout.flatten(obs)

    def act(self, name: str, args: tuple) -> tuple:
        if self.env is None:
            raise ActionError("the robot has not been reset to a task")
        if name == OBSERVE:
            return self.obs
        if name != self.layout.action:
            raise ActionError(f"robot {self.manifest.name} has no action {name}")
        if self.terminated or self.truncated:
            raise EpisodeEnd("terminated" if self.terminated else "truncated")
        a = self.layout.to_action(args, getattr(self.env.action_space, "dtype", None))
        obs, _, self.terminated, self.truncated, self.info = self.env.step(a)
        self.n_steps += 1
        self.obs = self.layout.flatten(obs)
        return self.obs

    def success(self) -> bool:
        if self.success_rule == "terminated":
            return bool(self.terminated)
        if self.success_rule == "truncated":
            return bool(self.truncated and not self.terminated)
        return bool(self.info.get("is_success", False))

    @property
    def sim_time(self) -> float:
        """Seconds: the environment's ``dt`` per step, else its ``render_fps`` rate."""
        if self.env is None:
            return 0.0
        dt = getattr(self.env.unwrapped, "dt", None)
        if dt is None:
            fps = self.env.metadata.get("render_fps")
            dt = 1.0 / fps if fps else 0.0
        return float(self.n_steps * dt)

    # ------------------------------------------------------------------ pictures, teachers

    def render(self, width: int = 640, height: int = 480, camera: str | None = None):
        if self.env is None:
            raise ActionError("the robot has not been reset to a task")
        if camera is not None:
            raise UsageError(f"robot {self.manifest.name} has no named cameras")
        image = np.asarray(self.env.render())
        if image.shape[:2] != (height, width):
            from PIL import Image
            image = np.asarray(Image.fromarray(image).resize((width, height)))
        return image

    def teacher(self, kind: str, seed: int | None = None, **options):
        teachers = self.gym.get("teachers") or {}
        if kind not in teachers:
            raise UsageError(f"robot {self.manifest.name} has no '{kind}' teacher "
                             f"(teachers: {', '.join(teachers) or 'none'})")
        cls = load_object(self.manifest, str(teachers[kind]), f"teacher {kind}")
        return cls(self, seed, **options)

    def close(self) -> None:
        for env, _ in self.envs.values():
            env.close()
        self.envs.clear()
        self.env = None
