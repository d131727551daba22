# A stock gymnasium environment as an hsl robot, with a scripted teacher: the gym robot kind's
# end-to-end test (tests/robots/test_gym.py) and the example in docs/robots.md.
hsl_robot: 1
name: cartpole
doc: gymnasium's CartPole-v1 through the gym robot kind.
kind: gym
gym:
  tasks:
    balance: {env: CartPole-v1, kwargs: {max_episode_steps: 100}, doc: keep the pole up for 100 steps}
  action: {name: Push, args: [side], members: [left, right]}
  observation:
    - {name: x, unit: m}
    - x_dot
    - {name: theta, unit: rad}
    - theta_dot
  success: truncated
  teachers: {balance: teacher.py:BalanceTeacher}
