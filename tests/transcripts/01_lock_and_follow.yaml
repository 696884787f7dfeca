name: lock on the guide, follow, stop
description: thesis §4.1 - the guide stands in front, is seen, asks to be followed, stops the chair.
turns:
  - guide: I am in front of you
    robot: "I can't see you. Please stand in front of me and say: I am in front of you."
    state: waiting
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
    state: locked
    action: guide locked
  - guide: do you see me
    robot: Yes, I see you.
  - guide: follow me
    robot: Okay, I'm following you.
    state: following
  - guide_at: [3.5, 0.2]
    moving: true
  - guide_at: [0.8, 0.0]
    note: inside the personal zone (< 1 m) the chair does not move
    moving: false
  - guide: stop
    robot: Okay, I've stopped.
    state: locked
    moving: false
