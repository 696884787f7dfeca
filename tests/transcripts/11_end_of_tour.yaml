name: end of the tour - confirm, finalize, segment, switch to navigation
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: we are in the kitchen
    robot: Did you say we are in the kitchen?
  - guide: yes
    robot: Okay, I have recorded the place kitchen.
  - guide: we are done with the tour
    robot: Are we done with the tour?
  - guide: no
    robot: Okay, let's continue the tour.
    mode: tour
  - pose: [12.0, 0.0, 0.0]
  - guide: I am near the printer
    robot: Did you say you are near the printer?
  - guide: yes
    robot: Okay, I have recorded the object printer.
  - guide: okay we are done with the tour
    robot: Are we done with the tour?
  - guide: yes
    robot: The tour is finished. I learned 1 place and 1 object. I am now in navigation mode.
    mode: navigation
    state: idle
