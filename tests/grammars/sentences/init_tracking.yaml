mode: tour
tests:
  - sentences:
      - "I am in front of you"
      - "I'm in front of you"
      - "i'm right in front of you now"
      - "Okay, I am standing in front of you."
      - "I'm standing right in front of the wheelchair"
      - "um I'm here"
      - "here I am"
      - "I'm ready"
      - "please start tracking me"
      - "can you track me"
      - "I am your guide"
    intent: init_tracking
