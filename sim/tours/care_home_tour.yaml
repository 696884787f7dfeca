# A narrated tour of the built-in care-home floor, shaped like thesis Table 7.1
# (10-15 minutes, 200-400 m, >= 6 places and >= 5 objects described, a room tagged twice).
# Format: docs/formats.md, "Tours".
name: care_home_tour
world: care_home
seed: 11
max_time: 1500
guide:
  speed: 1.0
  start: [7.0, 13.0, 3.14]
  pause_per_min: 0.4
  turn_back_per_min: 0.05
  walk_past_per_min: 0.0
route:
  - to: elevator lobby
    say: we are now in the elevator lobby
    pause: 2
  - to: elevator button
    say: I am near the elevator button
  - to: nurse's station
    say: this is the nurse's station
    pause: 2
  - to: dining room
    say:
      - {text: we are entering the dining room, when: enter}
      - this is the dining room
  - to: coffee machine
    say: we are near the coffee machine
  - to: kitchen
    say: we are in the kitchen
  - to: fridge
    say: this is the fridge
  - to: activities room
    say: we are now in the activities room
  - to: piano
    say: I am near the piano
  - to: television room
    say: this is the television room
  - to: television
    say: we are facing the television
  - to: living room
    say: we are in the living room
  - to: fish tank
    say: this is the fish tank
  - to: john's room
    say: this is john's room
  - to: wheelchair charger
    say: I am at the wheelchair charger
  - to: dining room
    say: we are back in the dining room
    pause: 2
  - to: [6.0, 12.5]
pedestrians:
  - {kind: walker, route: [dining room, television room, living room], speed: 1.1, start_time: 20}
  - {kind: walker, route: [kitchen, nurse's station], speed: 0.9, start_time: 60}
  - {kind: standing, at: activities room}
  - {kind: wheelchair, route: [laundry room, chapel], start_time: 10}
