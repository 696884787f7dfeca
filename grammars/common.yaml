# Shared by tour.yaml and navigation.yaml: vocabularies, yes/no answers, "stop".
# Format: Home Assistant hassil intents (templates: (a|b) alternatives, [optional],
# {list:slot} list values into a slot, <rule> expansion rules); see docs/grammar.md.
language: en

lists:
  place:
    vocab: places          # vocab/places.txt
  object:
    vocab: objects         # vocab/objects.txt
  new_place:
    open: place            # text only: up to 3 free words + the last word of a place or a head
    heads: [suite, area, wing, unit, closet, center, centre, corner, studio, room, space, bay, ward, clinic, pantry, den, nook, alcove, hall]
  keyword:
    values:
      - in: "wheelchair"
        out: "yes"

expansion_rules:
  the: "[a|an|the|this|that|our|my|your]"
  kw: "[{keyword:keyword}]"
  polite: "[(can|could|would|will) you] [please]"
  affirm: "(yes|yeah|yep|yup|yes yes|sure|correct|right|that's right|that is right|that's correct|that is correct|exactly|absolutely|affirmative|indeed|of course|definitely|uh huh|you got it|you're right|you are right|that's it|true|okay|ok|sure thing|certainly|yes sir|yes ma'am|correct yes|yes correct|yes indeed)"
  yes_tail: "(it is|we are|you are|i am|it does|i did|we do|i do|that's right|that is right|that's correct|that is correct|that's it|that's the one|that one)"
  deny: "(no|nope|nah|no no|negative|wrong|incorrect|not really|not at all|no way|that's wrong|that is wrong|that's not right|that is not right|that's incorrect|not quite|of course not|definitely not|absolutely not|no sir|no ma'am)"
  no_tail: "(wrong (room|place|one)|the wrong (room|place|one)|not really|it is not|it isn't|it's not|we are not|we're not|we aren't|you are not|you're not|you aren't|i am not|i'm not|it doesn't|it does not|i didn't|i did not|i don't|i do not|that's wrong|that is wrong|that's not right|not that one|that's not it|that is not it)"
  invalid: "(i don't know|i do not know|i'm not sure|i am not sure|not sure|no idea|i have no idea|i've no idea|i can't tell|i cannot tell|can't tell|hard to say|who knows|dunno|maybe|perhaps|possibly|neither|invalid|that's invalid|that is invalid|that doesn't make sense|that does not make sense|that question doesn't make sense|that question does not make sense|the question doesn't make sense|that makes no sense|makes no sense|doesn't make sense|i don't understand the question|i don't understand|that doesn't apply|it doesn't apply|does not apply|not applicable|i can't say|i cannot say|i couldn't say|i wouldn't know|i'm not certain|i am not certain|i don't remember|i forget|skip|skip that|skip the question|pass|no comment)"

intents:
  answer:
    data:
      - sentences:
          - "<affirm> [<yes_tail>]"
          - "<yes_tail>"
        slots:
          value: "yes"
      - sentences:
          - "<deny> [<no_tail>]"
          - "<no_tail>"
        slots:
          value: "no"
      - sentences:
          - "<invalid>"
          - "(no|sorry|hmm|um) <invalid>"
        slots:
          value: "invalid"

  stop:
    data:
      - sentences:
          - "<kw> [<polite>] (stop|halt|freeze|brake|pause|cancel|whoa) [now|right now|here|right here|there|right there|moving|the chair|the wheelchair|please]"
          - "<kw> (stop|halt) [<kw>]"
          - "<kw> [<polite>] (wait|hold on|hang on|hold it|hold up|stay|stay there|stay here|stay put|wait here|wait there|stay where you are|don't move|do not move|stop right there|stop right here|that's far enough|that is far enough|emergency stop|stand still|wait for me|cancel that|never mind)"
          - "<kw> [<polite>] (wait|hold on|hang on|stop|pause|stay here) (a|for a) (second|sec|moment|minute|bit|while)"
