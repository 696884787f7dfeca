name: unknown places and a "no" to the confirmation
mode: navigation
turns:
  - regions:
      - {label: kitchen, box: [0, 0, 4, 4]}
  - guide: wheelchair take me to the library
    robot: I don't know where the library is.
    state: idle
  - guide: wheelchair, go to the kitchen
    robot: Going to the kitchen?
  - guide: no
    robot: Okay. Where do you want to go?
    state: idle
  - guide: wheelchair, please take me to the television
    robot: I don't know where the television is.
