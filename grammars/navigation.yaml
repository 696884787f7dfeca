# Navigation grammar: what a resident says to the chair (thesis §3.5.4), with the keyword
# "wheelchair" ({keyword:keyword} sets slot keyword=yes when it is said).
# Templates are tried in file order (common.yaml first); the first full match wins.
language: en
include:
  - common.yaml

lists:
  activity:
    vocab: activities        # vocab/activities.txt ("I want to watch television")
  floor_ord:
    values:
      - in: "(first|ground)"
        out: "1"
      - in: "second"
        out: "2"
      - in: "third"
        out: "3"
      - in: "fourth"
        out: "4"
      - in: "fifth"
        out: "5"
  relation:                  # "the room across from the kitchen": a region by its relation
    values:                  # to a landmark (resolver.py; the grounding's relation models)
      - in: "(across from|opposite|opposite to|opposite from|across the hall from|on the other side of the hall from|facing)"
        out: across
      - in: "(next to|beside|adjacent to|next door to|right next to|just next to)"
        out: next_to
      - in: "(near|close to|near to|by|not far from|nearest to|closest to)"
        out: near
      - in: "(past|after|beyond|just past|just after|right past)"
        out: past
      - in: "(behind|in back of|at the back of)"
        out: behind

expansion_rules:
  want: "(i want to|i'd like to|i would like to|i need to|i wanna|i have to|i'd love to|let me|can i|could i|i'm going to|i am going to)"
  dest: "<the> ({place:label}|{object:label})"
  go: "(take me to|take me back to|take us to|go to|go back to|go over to|go into|drive to|drive me to|drive us to|drive over to|bring me to|bring me back to|bring us to|get me to|head to|head over to|head back to|move to|navigate to|return to|wheel me to|roll to|i want to go to|i would like to go to|i'd like to go to|i need to go to|i need to get to|i want to get to|i wanna go to|i'd like to visit|i want to visit|let's go to|let us go to|we are going to|we're going to|can we go to|could we go to|i'm going to|i am going to|i want to be in|i'd like to be in|i would like to be in|i need|i need to use|i have to use|i want)"

intents:
  goto:
    data:
      - sentences:   # a relation to a landmark: slots relation + landmark, no label
          - "<kw> <polite> <go> [the] (room|place|one|area) {relation:relation} <the> ({place:landmark}|{object:landmark}) [now|please] <kw>"
          - "<kw> <polite> (take|bring|drive|get) me (to|over to|into) [the] (room|place|one|area) {relation:relation} <the> ({place:landmark}|{object:landmark}) [now|please]"
      - sentences:
          - "<kw> <polite> <go> <dest> [now|please] <kw>"
          - "<kw> <polite> (take|bring|drive|get) me (to|over to|back to|into) <dest> [now|please]"
          - "{keyword:keyword} [to] <dest>"
          - "<kw> (the) ({place:label}|{object:label}) [please] {keyword:keyword}"
      - sentences:   # activities: the resolver maps them to places (destinations.toml)
          - "<kw> <polite> <want> {activity:label} [now|please] <kw>"
          - "<kw> <polite> take me (somewhere|where) (i can|to) {activity:label} [please]"

  floor:
    # the answer to "which floor?" (no keyword needed while the chair waits for it)
    data:
      - sentences:
          - "[<kw>] [(the one|the kitchen|it's|it is)] (on|at) the {floor_ord:floor} floor [please]"
          - "[<kw>] the {floor_ord:floor} (floor|one) [please]"

  where:
    data:
      - sentences:
          - "<kw> <polite> (where am i|where are we|where am i now|where are we now|where am i right now|where are we right now)"
          - "<kw> (what|which) (room|place|area|part of the building) (is this|am i in|are we in|is that)"
          - "<kw> (what is this|what's this) (place|room|area)"
          - "<kw> where is this"
          - "<kw> <polite> tell me where (i am|we are) [now]"
          - "<kw> do you know where (i am|we are) [now]"
          - "<kw> what place is this"
