name: a "no" offers the recognizer's next-best hypothesis
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - utterance:
      text: we are in the kitchen
      confidence: 0.7
      alternatives: [we are in the lounge, we are in the kitchen]
    robot: Did you say we are in the kitchen?
  - guide: no
    robot: Did you say we are in the lounge?
  - guide: yes
    robot: Okay, I have recorded the place lounge.
    tags:
      - {label: lounge, kind: place}
