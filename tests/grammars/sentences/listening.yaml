mode: tour
tests:
  - sentences:
      - "stop listening"
      - "Stop listening for a while."
      - "please stop listening to me"
      - "don't listen for now"
      - "you can stop listening now"
      - "go to sleep"
      - "ignore me for a bit"
    intent: stop_listening
  - sentences:
      - "resume listening"
      - "start listening again"
      - "you can listen again"
      - "listen to me"
      - "wake up"
      - "okay, listen again"
      - "I'm back"
    intent: resume_listening
