name: follow before the guide is locked
turns:
  - guide: follow me
    robot: "I can't see you. Please stand in front of me and say: I am in front of you."
    state: waiting
    moving: false
  - guide: do you see me
    robot: No, I can't see you.
  - guide_at: [2.0, 2.5]
    note: beside the chair, not in front of it
  - guide: I am in front of you
    robot: "I can't see you. Please stand in front of me and say: I am in front of you."
    state: waiting
