name: a description of a distant place (seed 000) is confirmed and recorded
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: the lounge is down the hallway
    robot: Did you say the lounge is down the hallway?
  - guide: yes
    robot: Okay, I will remember where the lounge is.
    action: describe lounge down hallway
  - guide: the kitchen is behind you
    robot: Did you say the kitchen is behind me?
  - guide: I don't know
    robot: Okay, never mind.
