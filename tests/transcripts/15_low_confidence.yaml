name: low recognizer confidence asks before acting
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - utterance: {text: follow me, confidence: 0.3}
    robot: "Did you say: follow me?"
    state: locked
  - guide: yes
    robot: Okay, I'm following you.
    state: following
  - utterance: {text: we are done with the tour, confidence: 0.2}
    robot: "Did you say: we are done with the tour?"
  - guide: no
    robot: Sorry. Please say it again.
    mode: tour
