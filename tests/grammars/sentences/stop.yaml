mode: tour
tests:
  - sentences:
      - "stop"
      - "Stop!"
      - "stop following me"
      - "stop following"
      - "please stop"
      - "wait"
      - "hold on"
      - "wait here for a moment"
      - "stop right there"
      - "don't follow me"
      - "hang on a second"
      - "okay stop here"
    intent: stop
  - mode: navigation
    sentences:
      - "stop"
      - "halt"
      - "cancel"
      - "never mind"
    intent: stop
  - mode: navigation
    sentences:
      - "wheelchair stop"
      - "Wheelchair, stop!"
      - "wheelchair, please stop now"
    intent: stop
    slots: {keyword: "yes"}
