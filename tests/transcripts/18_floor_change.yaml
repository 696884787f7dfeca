name: a floor change on a multi-floor tour reaches SLAM and the tags
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: we are on the second floor
    robot: Okay, we are on floor 2.
    action: floor 2
  - guide: we are in the lounge
    robot: Did you say we are in the lounge?
  - guide: yes
    robot: Okay, I have recorded the place lounge.
    tags: [{label: lounge}]
