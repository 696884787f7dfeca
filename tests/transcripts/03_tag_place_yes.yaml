name: tag a place, confirmed
turns:
  - pose: [2.0, 1.0, 0.0]
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: we are now in the kitchen
    robot: Did you say we are in the kitchen?
  - guide: yes
    robot: Okay, I have recorded the place kitchen.
    action: tag place kitchen
    tags:
      - {label: kitchen, kind: place, perspective: both, position: at}
