name: go to an object's room, then stop on the way
mode: navigation
turns:
  - regions:
      - {label: kitchen, box: [0, 0, 4, 4], objects: [microwave]}
      - {label: lounge, box: [30, 0, 40, 4]}
  - pose: [35.0, 2.0, 0.0]
  - guide: wheelchair, take me to the microwave
    robot: Going to the kitchen?
  - guide: yes
    robot: Okay, going to the kitchen.
    state: navigating
    moving: true
  - guide: stop
    robot: Okay, I've stopped.
    state: idle
    moving: false
