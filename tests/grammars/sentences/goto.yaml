mode: navigation
tests:
  - sentences:
      - "wheelchair, take me to the lounge"
      - "Wheelchair take me to the lounge."
      - "wheelchair, go to the lounge"
      - "wheelchair drive to the lounge"
      - "wheelchair, bring me to the lounge"
      - "wheelchair please take me to the lounge"
      - "hey wheelchair, could you take me to the lounge please"
      - "wheelchair, I want to go to the lounge"
      - "wheelchair, the lounge please"
    intent: goto
    slots: {keyword: "yes", label: lounge}
  - sentences:
      - "take me to the lounge"
      - "go to the lounge"
      - "I'd like to go to the lounge"
    intent: goto
    slots: {label: lounge}
  - sentences:
      - "wheelchair, take me to John's room"
      - "wheelchair take me to johns room"
    intent: goto
    slots: {keyword: "yes", label: john's room}
  - sentences:
      - "wheelchair, take me to the bathroom"
    intent: goto
    slots: {keyword: "yes", label: restroom}
  - sentences:
      - "wheelchair, take me to the coffee machine"
    intent: goto
    slots: {keyword: "yes", label: coffee machine}
  - sentences:
      - "wheelchair, go to the nurse's station"
      - "wheelchair go to the nurses station"
    intent: goto
    slots: {keyword: "yes", label: nurse's station}
  - sentences:
      - "wheelchair, take me to the room across from the nurse's station"
      - "wheelchair take me to the room opposite the nurses station"
      - "wheelchair, could you take me to the place across the hall from the nurse's station please"
    intent: goto
    slots: {keyword: "yes", relation: across, landmark: nurse's station}
  - sentences:
      - "wheelchair, go to the room next to the kitchen"
      - "wheelchair, take me to the room beside the kitchen"
    intent: goto
    slots: {keyword: "yes", relation: next_to, landmark: kitchen}
  - sentences:
      - "wheelchair, take me to the room past the chapel"
    intent: goto
    slots: {keyword: "yes", relation: past, landmark: chapel}
