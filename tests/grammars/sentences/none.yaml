# Out of domain: things people say on a tour (or to the chair) that are not commands.
mode: tour
tests:
  - sentences:
      - "this is a nice day"
      - "the weather is lovely today"
      - "how are you doing"
      - "my name is Mary"
      - "I'll show you around"
      - "watch out for the step"
      - "careful here"
      - "sorry about that"
      - "excuse me"
      - "hi there"
      - "the kitchen is where we eat"
      - "we're going to the kitchen next"
      - "I am going to show you the lounge"
      - "the residents love the garden"
      - "lunch is served at noon"
      - "don't worry about the noise"
      - "we usually have bingo on Tuesdays"
      - "that door is always locked"
      - "hello Bob"
      - "thank you"
      - "um"
      - "I forgot my keys"
      - "the kitchen gets really busy at lunch"
      - "this is where it gets tricky"
      - "kitchen the follow"
    intent: none
  - mode: navigation
    sentences:
      - "I'm hungry"
      - "what time is it"
      - "wheelchair"
      - "the lounge is nice"
      - "follow me"
    intent: none
