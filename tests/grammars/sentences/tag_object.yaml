mode: tour
tests:
  - sentences:
      - "I am near the drinking fountain"
      - "I'm next to the water fountain"
      - "I am by the water cooler"
    intent: tag_object
    slots: {view: guide, pos: near, label: drinking fountain}
  - sentences:
      - "we are at the coffee machine"
      - "we're now at the coffee maker"
    intent: tag_object
    slots: {view: both, pos: at, label: coffee machine}
  - sentences:
      - "you are facing the piano"
      - "you're looking at the piano"
    intent: tag_object
    slots: {view: robot, pos: facing, label: piano}
  - sentences:
      - "we are approaching the vending machine"
    intent: tag_object
    slots: {view: both, pos: approaching, label: vending machine}
  - sentences:
      - "this is the printer"
      - "here is the printer"
      - "the printer is right here"
      - "and here we have the printer"
    intent: tag_object
    slots: {view: both, pos: at, label: printer}
  - sentences:
      - "this is the fridge"
      - "this is the refrigerator"
    intent: tag_object
    slots: {view: both, pos: at, label: fridge}
