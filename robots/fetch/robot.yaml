hsl_robot: 1
name: fetch
doc: >
  A Fetch-like gripper over a table (second paper, §III; gymnasium-robotics' Fetch tasks).
  The hand is welded to a mocap target that Move shifts by 5 cm per unit and axis; the fingers
  are a force-limited position servo; the object is a 5 cm, 0.2 kg cube moved only through
  contacts.  Each Move runs 20 physics steps of 2 ms (0.04 s).  An episode may take at most 50
  Move actions (the paper's limit); the 51st raises an action error, which ends the episode
  unsuccessfully.  See robots/fetch/README.md.
adapter: adapter.py:FetchRobot
actions:
  Move:
    doc: >
      Shift the gripper's target by (dx, dy, dz) x 5 cm; each component saturates at 1 (5 cm
      per action), as gymnasium-robotics clips its actions, so a proportional command needs no
      clipping of its own.  gripper: -1 closes the fingers (squeezing at up to 15 N), +1 opens
      them 4.5 cm each.  Returns the observation after 0.04 s.
    args:
      - {name: dx, min: -100, max: 100}
      - {name: dy, min: -100, max: 100}
      - {name: dz, min: -100, max: 100}
      - {name: gripper, min: -1, max: 1}
    returns: &observation
      # gymnasium-robotics' 25-dim Fetch observation, in its order, then the desired goal.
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
      - {name: goal_x, unit: m}      # the desired goal (gymnasium's desired_goal)
      - {name: goal_y, unit: m}
      - {name: goal_z, unit: m}
  Observe:
    doc: The same observation as Move returns, without moving or advancing time (costs no action).
    returns: *observation
tasks:
  push:
    doc: push the cube to a goal on the table (FetchPush)
    max_steps: 500
  pick_and_place:
    doc: carry the cube to a goal on the table or, half the time, up to 45 cm above it (FetchPickAndPlace)
    max_steps: 500
  push_gate:
    doc: a barrier halves the table; pushing the cube onto the green button lowers it
    max_steps: 500
  push_gap:
    doc: a gap cut into the table between cube and goal; push the cube around it, over the bridge
    max_steps: 500
  pick_and_place_wall:
    doc: a 10 cm wall between cube and goal; lift the cube over it
    max_steps: 500
  pick_and_place_table:
    doc: the goal is on top of a 10 cm block placed at random
    max_steps: 500
teachers: [oracle]
