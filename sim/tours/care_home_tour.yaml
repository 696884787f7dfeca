# A narrated tour of the built-in care-home floor, shaped like thesis Table 7.1
# (10-15 minutes, 200-400 m, >= 6 places and >= 5 objects described, a room tagged twice).
# The guide stays a while in each room (``pause``: a real guide talks about the room, and the
# chair's questions are answered then). Format: docs/formats.md, "Tours".
name: care_home_tour
world: care_home
seed: 11
max_time: 2100               # a stall guard, not a pace: the guide alone takes ~1300 s
guide:
  speed: 0.8                   # leading pace (m/s): sim/guide.py GuideSettings
  start: [7.0, 13.0, 3.14]
  pause_per_min: 0.4
  turn_back_per_min: 0.05
  walk_past_per_min: 0.0
route:
  - to: elevator lobby
    say: we are now in the elevator lobby
    pause: 12
  - to: elevator button
    say: I am near the elevator button
    pause: 4
  - to: nurse's station
    say: this is the nurse's station
    pause: 12
  - to: desk
    say: this is the desk
    pause: 4
  - to: dining room
    say:
      - {text: we are entering the dining room, when: enter}
      - this is the dining room
    pause: 12
  - to: coffee machine
    say: we are near the coffee machine
    pause: 4
  - to: kitchen
    say: we are in the kitchen
    pause: 10
  - to: fridge
    say: this is the fridge
    pause: 4
  - to: activities room
    say: we are now in the activities room
    pause: 10
  - to: piano
    say: I am near the piano
    pause: 4
  - to: television room
    say: this is the television room
    pause: 10
  - to: television
    say: we are facing the television
    pause: 4
  - to: laundry room
    say: this is the laundry room
    pause: 8
  - to: main office
    say: we are in the main office
    pause: 10
  - to: library
    say: this is the library
    pause: 8
  - to: bookshelf
    say: I am near the bookshelf
    pause: 4
  - to: chapel
    say: we are now in the chapel
    pause: 8
  - to: living room
    say: we are in the living room
    pause: 10
  - to: fish tank
    say: this is the fish tank
    pause: 4
  - to: john's room
    say: this is john's room
    pause: 8
  - to: wheelchair charger
    say: I am at the wheelchair charger
    pause: 4
  - to: dining room
    say: we are back in the dining room
    pause: 4
  - to: [6.0, 12.5]
pedestrians:
  - {kind: walker, route: [dining room, television room, living room], speed: 1.1, start_time: 20}
  - {kind: walker, route: [kitchen, nurse's station], speed: 0.9, start_time: 60}
  - {kind: standing, at: activities room}
  - {kind: wheelchair, route: [laundry room, chapel], start_time: 10}
