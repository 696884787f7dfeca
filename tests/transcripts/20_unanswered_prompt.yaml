name: an unanswered confirmation is repeated once, then dropped; a late "yes" is not misapplied
turns:
  - guide_at: [1.5, 0.0]
  - guide: I am in front of you
    robot: I see you.
  - guide: we are now in the kitchen
    robot: Did you say we are in the kitchen?
  - wait: 5
    robot: []
  - wait: 7
    robot: Did you say we are in the kitchen?
    action: repeat prompt
  - wait: 12
    robot: Okay, never mind.
    action: prompt unanswered
  - guide: yes
    robot: Sorry, I didn't ask anything.
    tags: []
  - guide: we are now in the kitchen
    robot: Did you say we are in the kitchen?
  - wait: 9
    robot: []
  - guide: yes
    robot: Okay, I have recorded the place kitchen.
    tags: [{label: kitchen, kind: place}]
