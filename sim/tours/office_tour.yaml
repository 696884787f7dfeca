# A narrated tour of the built-in office floor (Stata-like), shaped like thesis Table 7.1.
# Format: docs/formats.md, "Tours".
name: office_tour
world: office
seed: 12
max_time: 1500
guide:
  speed: 1.0
  start: [7.0, 13.5, 3.14]
  pause_per_min: 0.4
  turn_back_per_min: 0.05
route:
  - to: elevator lobby
    say: this is the elevator lobby
    pause: 2
  - to: lab
    say:
      - {text: we are entering the lab, when: enter}
      - we are in the lab
  - to: whiteboard
    say: I am near the whiteboard
  - to: cubicle
    say: this is the cubicle
  - to: kitchen
    say: we are now in the kitchen
  - to: coffee machine
    say: this is the coffee machine
  - to: fridge
    say: we are near the fridge
  - to: lounge
    say: we are in the lounge
  - to: couch
    say: this is the couch
  - to: reading room
    say: this is the reading room
  - to: bookshelf
    say: I am near the bookshelf
  - to: copy room
    say: we are in the copy room
  - to: copier
    say: this is the copier
  - to: conference room
    say: this is the conference room
  - to: projector
    say: we are facing the projector
  - to: john's office
    say: this is john's office
  - to: kitchen
    say: we are back in the kitchen
    pause: 2
  - to: [6.0, 13.25]
pedestrians:
  - {kind: walker, route: [lab, lounge, copy room], speed: 1.2, start_time: 15}
  - {kind: walker, route: [kitchen, conference room], speed: 1.0, start_time: 40}
  - {kind: standing, at: cubicle}
  - {kind: wheelchair, route: [reading room, elevator lobby], start_time: 30}
