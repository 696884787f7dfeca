mode: tour
tests:
  - sentences:
      - "follow me"
      - "Follow me, please."
      - "start following me"
      - "okay, start following"
      - "you can follow me now"
      - "please follow me"
      - "could you follow me"
      - "come with me"
      - "let's go"
      - "come this way"
      - "keep following me"
      - "um, now follow me"
      - "alright let's get going"
    intent: follow
