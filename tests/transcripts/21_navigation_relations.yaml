name: a destination given by its relation to a known place (across from, next to), named or not
mode: navigation
turns:
  - regions:
      - {label: hallway, type: corridor, box: [0, 4, 30, 7]}
      - {label: kitchen, box: [0, 0, 10, 4]}
      - {label: dining room, box: [10, 0, 20, 4]}
      - {label: "", box: [0, 7, 10, 11]}
      - {label: lounge, box: [10, 7, 20, 11]}
  - pose: [25.0, 5.5, 3.14]
  - guide: wheelchair, take me to the room across from the kitchen
    note: the unnamed room facing the kitchen across the hall is named after the request
    robot: Going to the room across from the kitchen?
  - guide: yes
    robot: Okay, going to the room across from the kitchen.
  - wait: 30
    robot: We are in the room across from the kitchen.
    action: arrived room across from the kitchen
  - guide: wheelchair, take me to the room next to the kitchen
    note: next to = beside it along the hall, not across it
    robot: Going to the dining room?
  - guide: no
    robot: Okay. Where do you want to go?
  - guide: wheelchair, take me to the room across from the chapel
    note: a place this map does not have
    robot: I don't know where the room across from the chapel is.
