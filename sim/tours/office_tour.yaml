# A narrated tour of the built-in office floor (Stata-like), shaped like thesis Table 7.1
# (10-15 minutes, 200-400 m, >= 6 places and >= 5 objects described, a room tagged twice).
# The guide stays a while in each room (``pause``). Format: docs/formats.md, "Tours".
name: office_tour
world: office
seed: 12
max_time: 2100               # a stall guard, not a pace: the guide alone takes ~1300 s
guide:
  speed: 0.8                   # leading pace (m/s): sim/guide.py GuideSettings
  start: [7.0, 13.5, 3.14]
  pause_per_min: 0.4
  turn_back_per_min: 0.05
route:
  - to: elevator lobby
    say: this is the elevator lobby
    pause: 18
  - to: elevator button
    say: I am near the elevator button
    pause: 6
  - to: lab
    say:
      - {text: we are entering the lab, when: enter}
      - we are in the lab
    pause: 18
  - to: whiteboard
    say: I am near the whiteboard
    pause: 6
  - to: cubicle
    say: this is the cubicle
    pause: 15
  - to: kitchen
    say: we are now in the kitchen
    pause: 15
  - to: coffee machine
    say: this is the coffee machine
    pause: 6
  - to: fridge
    say: we are near the fridge
    pause: 6
  - to: lounge
    say: we are in the lounge
    pause: 15
  - to: couch
    say: this is the couch
    pause: 6
  - to: vending machine
    say: I am near the vending machine
    pause: 6
  - to: reading room
    say: this is the reading room
    pause: 15
  - to: bookshelf
    say: I am near the bookshelf
    pause: 6
  - to: restroom
    say: this is the restroom
    pause: 6
  - to: copy room
    say: we are in the copy room
    pause: 12
  - to: copier
    say: this is the copier
    pause: 6
  - to: sarah's office
    say: this is sarah's office
    pause: 9
  - to: conference room
    say: this is the conference room
    pause: 15
  - to: projector
    say: we are facing the projector
    pause: 6
  - to: john's office
    say: this is john's office
    pause: 9
  - to: kitchen
    say: we are back in the kitchen
    pause: 6
  - to: [6.0, 13.25]
pedestrians:
  - {kind: walker, route: [lab, lounge, copy room], speed: 1.2, start_time: 15}
  - {kind: walker, route: [kitchen, conference room], speed: 1.0, start_time: 40}
  - {kind: standing, at: cubicle}
  - {kind: wheelchair, route: [reading room, elevator lobby], start_time: 30}
