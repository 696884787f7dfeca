mode: tour
tests:
  - sentences:
      - "we are now in the kitchen"
      - "we're in the kitchen"
      - "We are in the kitchen."
      - "okay so now we're in the kitchen"
      - "um we are now at the kitchen"
      - "we are going through the kitchen"
    intent: tag_place
    slots: {view: both, pos: at, label: kitchen}
  - sentences:
      - "I am in the lounge"
      - "I'm now in the lounge"
      - "I am standing in the lounge"
    intent: tag_place
    slots: {view: guide, pos: at, label: lounge}
  - sentences:
      - "you are in the conference room"
      - "you're now in the meeting room"
    intent: tag_place
    slots: {view: robot, pos: at, label: conference room}
  - sentences:
      - "we are entering the dining room"
      - "we're now entering the dining hall"
      - "we've just entered the dining room"
    intent: tag_place
    slots: {view: both, pos: entering, label: dining room}
  - sentences:
      - "I'm entering the nurse's station"
    intent: tag_place
    slots: {view: guide, pos: entering, label: nurse's station}
  - sentences:
      - "this is the kitchen"
      - "This is the kitchen."
      - "here is the kitchen"
      - "here's the kitchen"
      - "and this is the kitchen"
      - "this room is the kitchen"
      - "welcome to the kitchen"
      - "this is called the kitchen"
      - "the kitchen is right here"
    intent: tag_place
    slots: {view: both, pos: at, label: kitchen}
  - sentences:
      - "this is John's room"
      - "this is johns room"
      - "THIS IS JOHN'S ROOM"
    intent: tag_place
    slots: {view: both, pos: at, label: john's room}
  - sentences:
      - "we have arrived at the elevator lobby"
      - "we've reached the elevator lobby"
    intent: tag_place
    slots: {view: both, pos: at, label: elevator lobby}
  - sentences:
      - "we are approaching the elevator"
      - "we're coming up to the lift"
    intent: tag_place
    slots: {view: both, pos: approaching, label: elevator}
  - sentences:
      - "I am facing the library"
    intent: tag_place
    slots: {view: guide, pos: facing, label: library}
  - sentences:
      - "we are near the restroom"
      - "we're next to the bathroom"
    intent: tag_place
    slots: {view: both, pos: near, label: restroom}
  - sentences:
      - "this is the physiotherapy suite"
    intent: tag_place
    slots: {view: both, pos: at, label: physiotherapy suite}
