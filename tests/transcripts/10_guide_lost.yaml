name: losing the guide stops the chair and says so
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: follow me
    robot: Okay, I'm following you.
  - guide_at: [4.0, 0.0]
    moving: true
  - guide_at: null
    event: guide_lost
    robot: I lost you. Please come back and stand in front of me.
    state: waiting
    moving: false
  - guide_at: [1.2, 0.1]
  - guide: I am in front of you
    robot: I see you.
    state: locked
