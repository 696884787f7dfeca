name: navigation mode answers only to the keyword
mode: navigation
turns:
  - regions:
      - {label: kitchen, box: [0, 0, 4, 4]}
      - {label: lounge, box: [4, 0, 10, 4], objects: [television]}
  - pose: [1.0, 1.0, 0.0]
  - guide: take me to the lounge
    robot: []
    state: idle
  - guide: wheelchair, take me to the lounge
    robot: Going to the lounge?
  - guide: yes
    robot: Okay, going to the lounge.
    state: navigating
  - wait: 3
    robot: We are in the lounge.
    event: arrived
    state: idle
  - guide: wheelchair where am I
    robot: We are in the lounge.
