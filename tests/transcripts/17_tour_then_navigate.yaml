name: a whole text tour, then navigation to a learned place
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: follow me
    robot: Okay, I'm following you.
  - pose: [0.0, 0.0, 0.0]
  - guide: we are in the kitchen
    robot: Did you say we are in the kitchen?
  - guide: yes
    robot: Okay, I have recorded the place kitchen.
  - pose: [15.0, 0.0, 0.0]
  - guide: we are now in the lounge
    robot: Did you say we are in the lounge?
  - guide: yes
    robot: Okay, I have recorded the place lounge.
  - guide: we are done with the tour
    robot: Are we done with the tour?
  - guide: yes
    robot: The tour is finished. I learned 2 places and 0 objects. I am now in navigation mode.
    mode: navigation
  - guide: wheelchair, take me to the kitchen
    robot: Going to the kitchen?
  - guide: yes
    robot: Okay, going to the kitchen.
    state: navigating
  - wait: 5
    robot: We are in the kitchen.
    state: idle
