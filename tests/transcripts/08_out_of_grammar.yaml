name: out-of-grammar speech gets a sorry and changes nothing
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
    state: locked
  - guide: the weather is lovely today
    robot: Sorry, I didn't understand.
    state: locked
  - guide: purple monkey dishwasher
    robot: Sorry, I didn't understand.
    state: locked
  - guide: yes
    robot: Sorry, I didn't ask anything.
    tags: []
