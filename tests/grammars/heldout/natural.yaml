# Held-out set v2: natural sentences written AFTER the last grammar change, without running
# them first. Do not tune the grammar to this file; when it has been used for tuning, rename it
# (like natural_v1.yaml) and write a fresh one. Measured by `tourguide parse --eval` and by
# `tourguide bench` (grammar_heldout_coverage).
mode: tour
tests:
  - sentences: ["hi chair, I'm the one standing in front of you"]
    intent: init_tracking
  - sentences: ["I'm standing here right in front of you"]
    intent: init_tracking
  - sentences: ["can you see me from there"]
    intent: query_tracking
  - sentences: ["have you got me now"]
    intent: query_tracking
  - sentences: ["okay then follow me please"]
    intent: follow
  - sentences: ["right, come along then"]
    intent: follow
  - sentences: ["start following me now"]
    intent: follow
  - sentences: ["please stop for a second"]
    intent: stop
  - sentences: ["stop, stop right there"]
    intent: stop
  - sentences: ["okay this is the cafeteria where everybody eats"]
    intent: none
  - sentences: ["and over here we have the music room"]
    intent: tag_place
    slots: {view: both, pos: at, label: music room}
  - sentences: ["now we are going into the chapel"]
    intent: tag_place
    slots: {view: both, pos: entering, label: chapel}
  - sentences: ["we're now at the main entrance"]
    intent: tag_place
    slots: {view: both, pos: at, label: entrance}
  - sentences: ["this is the sun room"]
    intent: tag_place
    slots: {view: both, pos: at, label: sun room}
  - sentences: ["here's the beauty salon"]
    intent: tag_place
    slots: {view: both, pos: at, label: beauty salon}
  - sentences: ["we've come to the quiet room"]
    intent: tag_place
    slots: {view: both, pos: at, label: quiet room}
  - sentences: ["we are walking through the courtyard"]
    intent: tag_place
    slots: {view: both, pos: at, label: courtyard}
  - sentences: ["you are now entering the visiting room"]
    intent: tag_place
    slots: {view: robot, pos: entering, label: visiting room}
  - sentences: ["this is Susan's room right here"]
    intent: tag_place
    slots: {view: both, pos: at, label: susan's room}
  - sentences: ["I am standing at the reception"]
    intent: tag_place
    slots: {view: guide, pos: at, label: reception}
  - sentences: ["this would be the storage room"]
    intent: tag_place
    slots: {view: both, pos: at, label: storage room}
  - sentences: ["we're approaching the stairs"]
    intent: tag_place
    slots: {view: both, pos: approaching, label: stairs}
  - sentences: ["here is the piano"]
    intent: tag_object
    slots: {view: both, pos: at, label: piano}
  - sentences: ["I'm standing next to the bookshelf"]
    intent: tag_object
    slots: {view: guide, pos: near, label: bookshelf}
  - sentences: ["we are right by the fireplace"]
    intent: tag_object
    slots: {view: both, pos: near, label: fireplace}
  - sentences: ["that's the microwave"]
    intent: tag_object
    slots: {view: both, pos: at, label: microwave}
  - sentences: ["the dining room is just past the lounge"]
    intent: describe
    slots: {figure: dining room, relation: past, landmark: lounge}
  - sentences: ["the laundry room is down this hallway"]
    intent: describe
    slots: {figure: laundry room, relation: down, landmark: hallway}
  - sentences: ["the chapel is on the other side of the courtyard"]
    intent: describe
    slots: {figure: chapel, relation: across, landmark: courtyard}
  - sentences: ["the gym is right next to the therapy room"]
    intent: describe
    slots: {figure: exercise room, relation: next_to, landmark: therapy room}
  - sentences: ["behind us is the garden"]
    intent: describe
    slots: {figure: garden, relation: behind, landmark: robot}
  - sentences: ["the elevator is on your right"]
    intent: describe
    slots: {figure: elevator, relation: right, landmark: robot}
  - sentences: ["the library is a little further down the hall"]
    intent: describe
    slots: {figure: library, relation: down, landmark: hallway}
  - sentences: ["the office is quite far from the dining room"]
    intent: describe
    slots: {figure: office, relation: away, landmark: dining room}
  - sentences: ["the restrooms are near the elevators"]
    intent: describe
    slots: {figure: restroom, relation: near, landmark: elevator}
  - sentences: ["we're all done for today"]
    intent: end_tour
  - sentences: ["the tour's over"]
    intent: end_tour
  - sentences: ["okay that was the whole tour"]
    intent: end_tour
  - sentences: ["please don't listen for a minute"]
    intent: stop_listening
  - sentences: ["okay you can listen to me now"]
    intent: resume_listening
  - sentences: ["yes, that's the one"]
    intent: answer
    slots: {value: "yes"}
  - sentences: ["yeah, correct"]
    intent: answer
    slots: {value: "yes"}
  - sentences: ["no, that's not right"]
    intent: answer
    slots: {value: "no"}
  - sentences: ["hmm, I really don't know"]
    intent: answer
    slots: {value: invalid}
  - sentences: ["this is where the residents get their hair done"]
    intent: none
  - sentences: ["be careful, the floor is wet"]
    intent: none
  - sentences: ["let me open the door for you"]
    intent: none
  - sentences: ["we have about ten minutes left"]
    intent: none
  - sentences: ["nobody uses the piano anymore"]
    intent: none
  - mode: navigation
    sentences: ["wheelchair, please drive me to the library"]
    intent: goto
    slots: {keyword: "yes", label: library}
  - mode: navigation
    sentences: ["wheelchair, I want to go to the dining room now"]
    intent: goto
    slots: {keyword: "yes", label: dining room}
  - mode: navigation
    sentences: ["wheelchair, take me over to the piano"]
    intent: goto
    slots: {keyword: "yes", label: piano}
  - mode: navigation
    sentences: ["wheelchair go back to the lobby"]
    intent: goto
    slots: {keyword: "yes", label: lobby}
  - mode: navigation
    sentences: ["could you take me to the chapel please"]
    intent: goto
    slots: {label: chapel}
  - mode: navigation
    sentences: ["wheelchair, where are we?"]
    intent: where
    slots: {keyword: "yes"}
  - mode: navigation
    sentences: ["wheelchair, what part of the building is this"]
    intent: where
    slots: {keyword: "yes"}
  - mode: navigation
    sentences: ["wheelchair, wait"]
    intent: stop
    slots: {keyword: "yes"}
  - mode: navigation
    sentences: ["wheelchair, what's for lunch"]
    intent: none
