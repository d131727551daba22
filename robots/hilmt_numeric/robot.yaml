hsl_robot: 1
name: hilmt_numeric
doc: >
  The Toyota HSR as the HIL-MT authors drove it (their envs/hsr.py), declared so that their
  published real-robot demonstrations can be imported, checked and learned from.  It is a
  manifest only: there is no adapter, so its programs cannot be run.  Every action takes and
  returns plain numbers, exactly as the authors had them (their perception took the dish
  class and colour as integer codes); robots/hilmt is the same robot with those as enums.
actions:
  MoveArm:
    doc: arm lift and the four arm joints
    args:
      - {name: lift, unit: m}
      - {name: arm_flex, unit: rad}
      - {name: arm_roll, unit: rad}
      - {name: wrist_flex, unit: rad}
      - {name: wrist_roll, unit: rad}
  MoveBaseAbs:
    doc: drive the base to a pose in the map frame at the given linear and angular speed
    args:
      - {name: x, unit: m}
      - {name: y, unit: m}
      - {name: heading, unit: rad}
      - {name: speed}
      - {name: turn_speed}
  MoveBaseRel:
    doc: drive the base by a displacement in its own frame at the given speeds
    args:
      - {name: dx, unit: m}
      - {name: dy, unit: m}
      - {name: rotation, unit: rad}
      - {name: speed}
      - {name: turn_speed}
  MoveGripper:
    doc: 0 opens the gripper, 1 closes it
    args: [{name: close, min: 0, max: 1}]
  MoveHead:
    doc: head pan and tilt
    args:
      - {name: pan, unit: rad}
      - {name: tilt, unit: rad}
  LocateObject:
    doc: >
      look for a dish of the given class and colour codes (0 = any); returns what was found
      (class 0 = nothing) and where in the image
    args:
      - {name: motion_count}
      - {name: class}
      - {name: colour}
    returns:
      - {name: class}
      - {name: colour}
      - {name: px, unit: px}
      - {name: py, unit: px}
  LocateMarkers:
    doc: image coordinates (u, v) of the eight corners of the two AR markers
    returns:
      - {name: u0, unit: px}
      - {name: v0, unit: px}
      - {name: u1, unit: px}
      - {name: v1, unit: px}
      - {name: u2, unit: px}
      - {name: v2, unit: px}
      - {name: u3, unit: px}
      - {name: v3, unit: px}
      - {name: u4, unit: px}
      - {name: v4, unit: px}
      - {name: u5, unit: px}
      - {name: v5, unit: px}
      - {name: u6, unit: px}
      - {name: v6, unit: px}
      - {name: u7, unit: px}
      - {name: v7, unit: px}
tasks:
  clear_table: {doc: carry every dish off the table to one drop-off place (task argument 0)}
  set_table: {doc: put each plate and cup at the place of its colour (task argument 1)}
