name: the three perspectives and entering
description: thesis §5.3.2 - "I am" tags the guide's pose, "you are" the chair's, "we are" both.
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: I am entering the lounge
    robot: Did you say you are entering the lounge?
  - guide: yes
    robot: Okay, I have recorded the place lounge.
  - pose: [10.0, 0.0, 0.0]
  - guide: you are in the elevator lobby
    robot: Did you say I am in the elevator lobby?
  - guide: yes
    robot: Okay, I have recorded the place elevator lobby.
    tags:
      - {label: lounge, perspective: guide, position: entering}
      - {label: elevator lobby, perspective: robot, position: at}
