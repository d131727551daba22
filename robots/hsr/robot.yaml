hsl_robot: 1
name: hsr
doc: >
  A simulated mobile manipulator like the Toyota HSR (HIL-MT paper, section V), in MuJoCo:
  a base that drives in x, y and heading, an arm (lift, arm flex, arm roll, wrist flex,
  wrist roll), a parallel gripper and an RGB head camera, in a room with two 45 cm tables
  (one ahead, one to the robot's left), a bin and two AR-style markers on the wall.  Every
  motion action runs the physics until the motion has settled.  Frames: x ahead, y left.
adapter: adapter.py:HsrRobot
enums:
  Dish: [none, any, plate, cup]
  Color: [none, any, blue, green, red]
actions:
  MoveArm:
    doc: move the arm joints to these positions (smoothly, until settled)
    args:
      - {name: lift, unit: m, min: 0, max: 0.69}
      - {name: arm_flex, unit: deg, min: -150, max: 0}
      - {name: arm_roll, unit: deg, min: -114, max: 210}
      - {name: wrist_flex, unit: deg, min: -110, max: 70}
      - {name: wrist_roll, unit: deg, min: -110, max: 210}
  MoveGripper:
    doc: 0 opens the gripper, 1 closes it (a closed grip holds what both fingers touch)
    args: [{name: close, min: 0, max: 1}]
  MoveBaseAbs:
    doc: drive the base to a pose in the robot's initial frame (small localisation error)
    args:
      - {name: x, unit: m, min: -1.5, max: 1.5}
      - {name: y, unit: m, min: -1.5, max: 1.5}
      - {name: heading, unit: deg, min: -180, max: 180}
  MoveBaseRel:
    doc: >
      drive the base by (dx, dy) in its current frame and turn it by rotation; the
      odometry slips about 2% of the distance driven and 1% of the angle turned
    args:
      - {name: dx, unit: m, min: -1, max: 1}
      - {name: dy, unit: m, min: -1, max: 1}
      - {name: rotation, unit: deg, min: -180, max: 180}
  MoveHead:
    doc: point the head camera (pan left positive, tilt up positive)
    args:
      - {name: pan, unit: deg, min: -220, max: 100}
      - {name: tilt, unit: deg, min: -90, max: 30}
  LocateDish:
    doc: >
      the nearest (lowest in the image) visible dish of this type and colour ('any' matches
      all) and the pixel position of its centre in the 640x480 head image; (none, none, 0, 0)
      when nothing matches or the detector misses (about 5% of calls)
    args:
      - {name: type, type: Dish}
      - {name: color, type: Color}
    returns:
      - {name: type, type: Dish}
      - {name: color, type: Color}
      - {name: px, unit: px}
      - {name: py, unit: px}
  LocateMarkers:
    doc: >
      pixel positions (u, v) of the four corners of the left then the right marker,
      clockwise from the top left, and whether both were found; a marker not seen (or a
      missed call, about 5%) reads as eight zeros, and found is false
    returns:
      - {name: l0u, unit: px}
      - {name: l0v, unit: px}
      - {name: l1u, unit: px}
      - {name: l1v, unit: px}
      - {name: l2u, unit: px}
      - {name: l2v, unit: px}
      - {name: l3u, unit: px}
      - {name: l3v, unit: px}
      - {name: r0u, unit: px}
      - {name: r0v, unit: px}
      - {name: r1u, unit: px}
      - {name: r1v, unit: px}
      - {name: r2u, unit: px}
      - {name: r2v, unit: px}
      - {name: r3u, unit: px}
      - {name: r3v, unit: px}
      - {name: found, type: bool}
tasks:
  clear_table:
    doc: 2-6 dishes (plates and cups; blue, green, red) on the front table; all must end in the bin
    max_steps: 20000
  set_table:
    doc: >
      the first 2-6 of (blue plate, blue cup, green plate, ...) on the front table; each plate
      to its colour's place on the left table, its cup centred on it
    max_steps: 20000
  pyramid2: {doc: "a 2-level pyramid of glasses (3) against the markers", max_steps: 20000}
  pyramid3: {doc: "a 3-level pyramid of glasses (6)", max_steps: 40000}
  pyramid4: {doc: "a 4-level pyramid of glasses (10)", max_steps: 60000}
  pyramid5: {doc: "a 5-level pyramid of glasses (15)", max_steps: 80000}
teachers: [oracle, keyboard]
