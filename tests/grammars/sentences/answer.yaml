mode: both
tests:
  - sentences:
      - "yes"
      - "Yes."
      - "yeah"
      - "yep"
      - "yes it is"
      - "that's right"
      - "correct"
      - "okay"
      - "yes we are"
    intent: answer
    slots: {value: "yes"}
  - sentences:
      - "no"
      - "No!"
      - "nope"
      - "no it's not"
      - "no it isn't"
      - "that's wrong"
      - "not really"
    intent: answer
    slots: {value: "no"}
  - sentences:
      - "I don't know"
      - "i'm not sure"
      - "no idea"
      - "that doesn't make sense"
      - "invalid"
      - "I have no idea"
    intent: answer
    slots: {value: invalid}
