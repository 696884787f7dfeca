name: stop listening and resume listening
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: stop listening
    robot: Okay, I'll stop listening. Say 'resume listening' when you need me.
  - guide: follow me
    robot: []
    state: locked
  - guide: we are in the kitchen
    robot: []
    tags: []
  - guide: resume listening
    robot: I'm listening again.
  - guide: follow me
    robot: Okay, I'm following you.
    state: following
