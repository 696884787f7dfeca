mode: tour
tests:
  - sentences:
      - "do you see me"
      - "Do you see me?"
      - "can you see me now"
      - "are you tracking me"
      - "have you found me yet"
      - "did you find me"
      - "are you locked on"
      - "you see me?"
      - "okay do you have me"
      - "am I in view"
    intent: query_tracking
