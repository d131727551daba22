hsl_robot: 1
name: fetch
doc: >
  gymnasium-robotics' 7-DoF Fetch arm (FetchPush and FetchPickAndPlace of Transfer of
  Hierarchical Reinforcement Learning Structures for Robotic Manipulation Tasks, now
  FetchPush-v4 and FetchPickAndPlace-v4) and that paper's four variants of them, registered as
  hsl/FetchPushGate-v0, hsl/FetchPushGap-v0, hsl/FetchPickAndPlaceWall-v0 and
  hsl/FetchPickAndPlaceTable-v0 (robots/fetch/envs.py), driven through the gym robot kind.
  Move is one environment step (20 physics steps of 2 ms, 0.04 s); an episode ends after 50
  (gymnasium's time limit), successful if the cube is then within 5 cm of the goal.  See
  robots/fetch/README.md.
kind: gym
adapter: adapter.py:FetchRobot
gym:
  imports: [envs.py]   # registers the variants (and makes the stock ids run on mujoco 4)
  tasks:
    push: {env: FetchPush-v4, doc: push the cube to a goal on the table (FetchPush), max_steps: 1000}
    pick_and_place:
      env: FetchPickAndPlace-v4
      doc: carry the cube to a goal on the table or, half the time, up to 45 cm above it (FetchPickAndPlace)
      max_steps: 1000
    push_gate:
      env: hsl/FetchPushGate-v0
      doc: a barrier halves the table; pushing the cube onto the green button lowers it
      max_steps: 1000
    push_gap:
      env: hsl/FetchPushGap-v0
      doc: a gap cut into the table between cube and goal; push the cube around it, over the bridge
      max_steps: 1000
    pick_and_place_wall:
      env: hsl/FetchPickAndPlaceWall-v0
      doc: a 10 cm wall between cube and goal; lift the cube over it
      max_steps: 1000
    pick_and_place_table:
      env: hsl/FetchPickAndPlaceTable-v0
      doc: the goal is on top of a 10 cm block placed at random
      max_steps: 1000
  action:
    name: Move
    # gymnasium's action: the gripper's displacement x 5 cm per axis and the fingers (-1
    # closes, +1 opens), each clipped to [-1, 1] as the environment clips it; accepting +-100
    # lets a proportional command (target - grip) / 5 cm need no clipping of its own.
    args:
      - {name: dx, min: -100, max: 100}
      - {name: dy, min: -100, max: 100}
      - {name: dz, min: -100, max: 100}
      - {name: gripper, min: -100, max: 100}
  observation:
    # gymnasium-robotics' 25-value Fetch observation, in its order, then the desired goal
    # (a sketch needs it: skills see nothing but returns).  The achieved goal (the cube's
    # position) is obj_x, obj_y, obj_z already.
    observation:
      - {name: grip_x, unit: m}      # gripper (the point between the fingertips)
      - {name: grip_y, unit: m}
      - {name: grip_z, unit: m}
      - {name: obj_x, unit: m}       # object centre
      - {name: obj_y, unit: m}
      - {name: obj_z, unit: m}
      - {name: rel_x, unit: m}       # object - gripper
      - {name: rel_y, unit: m}
      - {name: rel_z, unit: m}
      - {name: finger_l, unit: m}    # finger openings (0 = closed)
      - {name: finger_r, unit: m}
      - {name: rot_x, unit: rad}     # object orientation, static x-y-z Euler angles
      - {name: rot_y, unit: rad}
      - {name: rot_z, unit: rad}
      - {name: velp_x, unit: m}      # object velocity relative to the gripper, per action (x 0.04 s)
      - {name: velp_y, unit: m}
      - {name: velp_z, unit: m}
      - {name: velr_x, unit: rad}    # object angular velocity, per action
      - {name: velr_y, unit: rad}
      - {name: velr_z, unit: rad}
      - {name: grip_vx, unit: m}     # gripper velocity, per action
      - {name: grip_vy, unit: m}
      - {name: grip_vz, unit: m}
      - {name: finger_vl, unit: m}   # finger velocities, per action
      - {name: finger_vr, unit: m}
    desired_goal:
      - {name: goal_x, unit: m}
      - {name: goal_y, unit: m}
      - {name: goal_z, unit: m}
  success: is_success
  teachers: {oracle: teacher.py:OracleTeacher}
