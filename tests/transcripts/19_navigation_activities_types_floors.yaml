name: requests by activity, by type (the nearest), and a choice between floors
mode: navigation
turns:
  - regions:
      - {label: lounge, box: [0, 0, 6, 6], objects: [television]}
      - {label: bathroom, box: [6, 0, 9, 3]}
      - {label: bathroom, box: [40, 0, 43, 3]}
      - {label: dining room, box: [9, 0, 20, 6]}
      - {label: kitchen, box: [20, 0, 25, 6]}
      - {label: kitchen, box: [0, 0, 5, 5], floor: "2"}
  - pose: [38.0, 1.0, 0.0]
  - guide: wheelchair, I want to watch television
    robot: Going to the lounge?
  - guide: no
    robot: Okay. Where do you want to go?
  - guide: wheelchair, take me to a restroom
    note: synonym of bathroom; the nearest of two
    robot: Going to the bathroom?
  - guide: yes
    robot: Okay, going to the bathroom.
  - wait: 3
    robot: We are in the bathroom.
    action: arrived bathroom
  - guide: wheelchair, I would like to have lunch
    robot: Going to the dining room?
  - guide: no
    robot: Okay. Where do you want to go?
  - guide: wheelchair take me to the kitchen
    robot: "Which kitchen do you mean: the kitchen on floor 1 or the kitchen on floor 2?"
  - guide: the second floor
    robot: Going to the kitchen on floor 2?
