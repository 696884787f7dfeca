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
  - guide: we are facing the drinking fountain
    robot: Did you say we are facing the drinking fountain?
  - guide: yes
    robot: Okay, I have recorded the object drinking fountain.
    tags:
      - {label: microwave, kind: object}
      - {label: drinking fountain, kind: object, position: facing}
