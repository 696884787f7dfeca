mode: tour
tests:
  - sentences:
      - "the lounge is down the hallway"
      - "The lounge is down the hall."
      - "the lounge is down the corridor"
      - "the lounge's down the hall"
      - "down the hall is the lounge"
    intent: describe
    slots: {figure: lounge, relation: down, landmark: hallway}
  - sentences:
      - "the lounge is behind you"
      - "behind you is the lounge"
      - "the lounge is behind us"
    intent: describe
    slots: {figure: lounge, relation: behind, landmark: robot}
  - sentences:
      - "the lab is near the kitchen"
      - "the laboratory is close to the kitchen"
    intent: describe
    slots: {figure: lab, relation: near, landmark: kitchen}
  - sentences:
      - "on my right is the kitchen"
      - "the kitchen is on my right"
      - "to my right is the kitchen"
    intent: describe
    slots: {figure: kitchen, relation: right, landmark: guide}
  - sentences:
      - "the kitchen is on your left"
      - "on your left is the kitchen"
    intent: describe
    slots: {figure: kitchen, relation: left, landmark: robot}
  - sentences:
      - "the elevator is across from the lounge"
      - "the elevator is opposite the lounge"
    intent: describe
    slots: {figure: elevator, relation: across, landmark: lounge}
  - sentences:
      - "the library is next to the chapel"
      - "the library is right beside the chapel"
    intent: describe
    slots: {figure: library, relation: next_to, landmark: chapel}
  - sentences:
      - "the gym is far from the kitchen"
      - "the exercise room is away from the kitchen"
    intent: describe
    slots: {figure: exercise room, relation: away, landmark: kitchen}
  - sentences:
      - "the restroom is past the elevator"
      - "the bathroom is just past the elevator"
    intent: describe
    slots: {figure: restroom, relation: past, landmark: elevator}
  - sentences:
      - "the cafeteria is in front of you"
      - "the cafeteria is straight ahead"
    intent: describe
    slots: {figure: cafeteria, relation: front, landmark: robot}
  - sentences:
      - "the chapel is to the left"
    intent: describe
    slots: {figure: chapel, relation: left, landmark: robot}
  - sentences:
      - "the nurse's station is down the hall"
    intent: describe
    slots: {figure: nurse's station, relation: down, landmark: hallway}
