hsl_robot: 1
name: lab
doc: >
  A manifest-only robot for the checker's diagnostic tests (tests/data/check/*.hsl): it has
  no adapter, so its sketches are checked, never run.
enums:
  Side: [left, right]
  Kind: [cup, plate]
actions:
  Move:
    args: [{name: dx, unit: m}]
    returns: [{name: x, unit: m}]
  Sense:
    returns: [{name: x, unit: m}, {name: goal, unit: m}]
  Look:
    returns: [{name: side, type: Side}]
  Locate:
    args: [{name: kind, type: Kind}]
    returns: [{name: kind, type: Kind}, {name: px, unit: px}, {name: py, unit: px}]
  Grip:
    args: [{name: close}]
  Noop: {}
  Turn:
    args: [{name: da, unit: rad, min: -1, max: 1}]
tasks:
  fetch: {doc: bring a cup}
  sort: {doc: sort the dishes}
