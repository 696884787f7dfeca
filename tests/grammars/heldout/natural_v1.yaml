# Held-out set v1: natural sentences written to sound like real tour guides and residents,
# NOT copied from the templates. Measured BLIND once: 52/74 = 70.3% (intent and slots exact).
# The grammar was then generalized from the failure categories (vocatives, plurals, past
# tenses, repeated words, leading "right", word order), so this file is no longer blind: it
# is kept as a regression set. The blind estimate is natural.yaml (v2), written afterwards.
mode: tour
tests:
  - sentences: ["alright, I'm standing in front of you now, can you see me?"]
    intent: none
  - sentences: ["okay wheelchair, I'm right in front of you"]
    intent: init_tracking
  - sentences: ["so I'm over here in front of you"]
    intent: init_tracking
  - sentences: ["are you able to see me"]
    intent: query_tracking
  - sentences: ["can you see me okay"]
    intent: query_tracking
  - sentences: ["do you see me now?"]
    intent: query_tracking
  - sentences: ["okay, follow me now"]
    intent: follow
  - sentences: ["alright then, come follow me"]
    intent: follow
  - sentences: ["now please start following me"]
    intent: follow
  - sentences: ["let's head out"]
    intent: follow
  - sentences: ["follow along behind me"]
    intent: follow
  - sentences: ["ok stop there"]
    intent: stop
  - sentences: ["whoa, stop stop"]
    intent: stop
  - sentences: ["hold on a sec"]
    intent: stop
  - sentences: ["wait a minute"]
    intent: stop
  - sentences: ["so this here is the kitchen"]
    intent: tag_place
    slots: {view: both, pos: at, label: kitchen}
  - sentences: ["and now we're in the dining room"]
    intent: tag_place
    slots: {view: both, pos: at, label: dining room}
  - sentences: ["right, so this is the main lounge"]
    intent: tag_place
    slots: {view: both, pos: at, label: main lounge}
  - sentences: ["we are now entering the library"]
    intent: tag_place
    slots: {view: both, pos: entering, label: library}
  - sentences: ["this room right here is the chapel"]
    intent: tag_place
    slots: {view: both, pos: at, label: chapel}
  - sentences: ["we just walked into the activities room"]
    intent: tag_place
    slots: {view: both, pos: entering, label: activities room}
  - sentences: ["here we are at the nurses' station"]
    intent: tag_place
    slots: {view: both, pos: at, label: nurse's station}
  - sentences: ["this is Mary's room"]
    intent: tag_place
    slots: {view: both, pos: at, label: mary's room}
  - sentences: ["okay, this is the TV room"]
    intent: tag_place
    slots: {view: both, pos: at, label: television room}
  - sentences: ["I'm now standing in the laundry room"]
    intent: tag_place
    slots: {view: guide, pos: at, label: laundry room}
  - sentences: ["you're in the elevator lobby now"]
    intent: tag_place
    slots: {view: robot, pos: at, label: elevator lobby}
  - sentences: ["this area is the waiting room"]
    intent: tag_place
    slots: {view: both, pos: at, label: waiting room}
  - sentences: ["this is our break room"]
    intent: tag_place
    slots: {view: both, pos: at, label: break room}
  - sentences: ["we're passing the front desk"]
    intent: tag_place
    slots: {view: both, pos: near, label: reception}
  - sentences: ["we are coming into the cafeteria"]
    intent: tag_place
    slots: {view: both, pos: entering, label: cafeteria}
  - sentences: ["so I'm next to the fish tank"]
    intent: tag_object
    slots: {view: guide, pos: near, label: fish tank}
  - sentences: ["this is the coffee machine over here"]
    intent: tag_object
    slots: {view: both, pos: at, label: coffee machine}
  - sentences: ["right here is the fire extinguisher"]
    intent: tag_object
    slots: {view: both, pos: at, label: fire extinguisher}
  - sentences: ["we're standing by the vending machines"]
    intent: tag_object
    slots: {view: both, pos: near, label: vending machine}
  - sentences: ["I'm at the microwave"]
    intent: tag_object
    slots: {view: guide, pos: at, label: microwave}
  - sentences: ["the bathroom is just down the hall"]
    intent: describe
    slots: {figure: restroom, relation: down, landmark: hallway}
  - sentences: ["the elevators are at the end of the hallway"]
    intent: describe
    slots: {figure: elevator, relation: down, landmark: hallway}
  - sentences: ["the library is across the hall from the chapel"]
    intent: describe
    slots: {figure: library, relation: across, landmark: chapel}
  - sentences: ["just to your right is the gym"]
    intent: describe
    slots: {figure: exercise room, relation: right, landmark: robot}
  - sentences: ["the kitchen is right behind you"]
    intent: describe
    slots: {figure: kitchen, relation: behind, landmark: robot}
  - sentences: ["the dining room is next to the kitchen"]
    intent: describe
    slots: {figure: dining room, relation: next_to, landmark: kitchen}
  - sentences: ["and the lounge is over on the left"]
    intent: describe
    slots: {figure: lounge, relation: left, landmark: robot}
  - sentences: ["the conference room is past the copy room"]
    intent: describe
    slots: {figure: conference room, relation: past, landmark: copy room}
  - sentences: ["the chapel isn't far from the library"]
    intent: describe
    slots: {figure: chapel, relation: near, landmark: library}
  - sentences: ["the mail room is around the corner from the elevator"]
    intent: describe
    slots: {figure: mail room, relation: near, landmark: elevator}
  - sentences: ["there's a restroom on your left"]
    intent: describe
    slots: {figure: restroom, relation: left, landmark: robot}
  - sentences: ["that's it, the tour is finished"]
    intent: end_tour
  - sentences: ["okay, we're finished with the tour now"]
    intent: end_tour
  - sentences: ["and that's the tour"]
    intent: end_tour
  - sentences: ["I think that's everything"]
    intent: end_tour
  - sentences: ["can you stop listening for a bit"]
    intent: stop_listening
  - sentences: ["don't listen to this part"]
    intent: stop_listening
  - sentences: ["ok you can start listening again"]
    intent: resume_listening
  - sentences: ["start listening to me again please"]
    intent: resume_listening
  - sentences: ["yes that's correct"]
    intent: answer
    slots: {value: "yes"}
  - sentences: ["yeah it is"]
    intent: answer
    slots: {value: "yes"}
  - sentences: ["no, it's not"]
    intent: answer
    slots: {value: "no"}
  - sentences: ["nope, wrong room"]
    intent: answer
    slots: {value: "no"}
  - sentences: ["um I'm not really sure"]
    intent: answer
    slots: {value: invalid}
  - sentences: ["that question doesn't really make sense"]
    intent: answer
    slots: {value: invalid}
  - sentences: ["the residents eat lunch here every day"]
    intent: none
  - sentences: ["mind your head"]
    intent: none
  - sentences: ["we'll come back here later"]
    intent: none
  - sentences: ["is everything okay with you"]
    intent: none
  - mode: navigation
    sentences: ["wheelchair, could you please bring me to the dining room"]
    intent: goto
    slots: {keyword: "yes", label: dining room}
  - mode: navigation
    sentences: ["wheelchair I'd like to go to the chapel please"]
    intent: goto
    slots: {keyword: "yes", label: chapel}
  - mode: navigation
    sentences: ["wheelchair, let's go to the garden"]
    intent: goto
    slots: {keyword: "yes", label: garden}
  - mode: navigation
    sentences: ["wheelchair, head over to the nurses station"]
    intent: goto
    slots: {keyword: "yes", label: nurse's station}
  - mode: navigation
    sentences: ["wheelchair can you take me back to my room"]
    intent: goto
    slots: {keyword: "yes", label: bedroom}
  - mode: navigation
    sentences: ["wheelchair, I need the bathroom"]
    intent: goto
    slots: {keyword: "yes", label: restroom}
  - mode: navigation
    sentences: ["wheelchair, which room am I in?"]
    intent: where
    slots: {keyword: "yes"}
  - mode: navigation
    sentences: ["wheelchair where are we right now"]
    intent: where
    slots: {keyword: "yes"}
  - mode: navigation
    sentences: ["wheelchair, stop right here"]
    intent: stop
    slots: {keyword: "yes"}
  - mode: navigation
    sentences: ["wheelchair, is it raining outside"]
    intent: none
