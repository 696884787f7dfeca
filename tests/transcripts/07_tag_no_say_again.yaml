name: a "no" without alternatives asks again; the correction keeps the original time
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: we are in the kitchen
    robot: Did you say we are in the kitchen?
  - guide: no
    robot: Sorry. Where are we? Please say it again.
  - wait: 3
  - guide: we are in the dining room
    robot: Did you say we are in the dining room?
  - guide: yes
    robot: Okay, I have recorded the place dining room.
    tags:
      - {label: dining room, kind: place}
