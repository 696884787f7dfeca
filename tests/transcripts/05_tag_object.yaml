name: tag objects
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: I am near the microwave
    robot: Did you say you are near the microwave?
  - guide: yes
    robot: Okay, I have recorded the object microwave.
    tags:
      - {label: microwave, kind: object, perspective: guide}
  - guide: we are facing the water fountain
    robot: Did you say we are facing the water fountain?
  - guide: yes
    robot: Okay, I have recorded the object water fountain.
    tags:
      - {label: microwave, kind: object}
      - {label: water fountain, kind: object, position: facing}
