mode: tour
tests:
  - sentences:
      - "we are on the second floor"
      - "We're now on the second floor."
      - "okay we are at the second floor now"
      - "welcome to the second floor"
      - "we've arrived on the second floor"
    intent: floor
    slots: {floor: "2"}
  - sentences:
      - "now we're on floor three"
      - "this is floor three"
      - "I'm on the third floor"
    intent: floor
    slots: {floor: "3"}
  - sentences:
      - "this is the first floor"
      - "we are on the ground floor"
    intent: floor
    slots: {floor: "1"}
