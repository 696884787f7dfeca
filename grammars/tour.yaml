# Tour grammar: what the guide says on a narrated tour (thesis §5.3.2, seed 000).
# Templates are tried in file order (common.yaml first); the first full match wins.
language: en
include:
  - common.yaml
# The guide may address the chair anywhere ("okay wheelchair, follow me"): ignored like fillers.
vocatives: [wheelchair]

lists:
  view:                      # perspective of a tagging (thesis §5.3.2)
    values:
      - in: "(i am|i'm)"
        out: guide
      - in: "(we are|we're)"
        out: both
      - in: "(you are|you're)"
        out: robot
  view_have:
    values:
      - in: "(i have|i've)"
        out: guide
      - in: "(we have|we've)"
        out: both
      - in: "(you have|you've)"
        out: robot
  pos_place:                 # where the speaker is relative to the place
    values:
      - in: "(in|at|inside|in here in|standing in|sitting in|going through|passing through|walking through|moving through|rolling through|in the middle of|located in|here in|here at|right in|right at|currently in|over in|down in|up in|out in|back in|standing at|in the)"
        out: at
      - in: "(entering|coming into|going into|walking into|heading into|stepping into|moving into|rolling into|driving into|getting into|going in to|coming in to|about to enter|turning into)"
        out: entering
      - in: "(facing|looking at|looking into|in front of|right in front of|standing in front of|at the door of|at the door to|at the entrance of|at the entrance to|at the doorway of|at the doorway to|outside|just outside|right outside|outside of)"
        out: facing
      - in: "(approaching|coming up to|coming up on|coming to|getting close to|getting near|nearing|almost at|almost in|about to reach)"
        out: approaching
      - in: "(near|next to|beside|by|close to|right by|right next to|near to|not far from|just by|just next to|standing next to|standing by|standing near|passing|passing by|going past|going by|walking past|walking by|driving past|rolling past)"
        out: near
  pos_object:
    values:
      - in: "(at|standing at|sitting at|right at|here at)"
        out: at
      - in: "(facing|looking at|in front of|right in front of|standing in front of)"
        out: facing
      - in: "(approaching|coming up to|coming up on|coming to|getting close to|nearing|almost at)"
        out: approaching
      - in: "(near|next to|beside|by|close to|right by|right next to|near to|not far from|just by|just next to|standing next to|standing by|standing near|sitting next to|sitting by)"
        out: near
  relation:                  # spatial relations of seed 000 (allocentric forms)
    values:
      - in: "(near|close to|near to|by|not far from|around the corner from|close by|nearby)"
        out: near
      - in: "(away from|far from|far away from|a long way from|a ways from)"
        out: away
      - in: "(in front of|ahead of|before)"
        out: front
      - in: "(behind|in back of|at the back of|back behind)"
        out: behind
      - in: "(on the left of|to the left of|left of|on the left side of|to the left side of|on the left hand side of)"
        out: left
      - in: "(on the right of|to the right of|right of|on the right side of|to the right side of|on the right hand side of)"
        out: right
      - in: "(down|down from|at the end of|along|further down|farther down|down along|all the way down|up|up along)"
        out: down
      - in: "(across|across from|opposite|opposite to|opposite from|across the hall from|on the other side of|facing)"
        out: across
      - in: "(next to|beside|adjacent to|next door to|alongside|right next to|just next to)"
        out: next_to
      - in: "(past|after|beyond|just past|just after|right past|right after)"
        out: past
  side:
    values:
      - in: "(left|left hand|left side|left hand side)"
        out: left
      - in: "(right|right hand|right side|right hand side)"
        out: right
  ego:                       # egocentric landmarks
    values:
      - in: "(you|the chair|the wheelchair|yourself)"
        out: robot
      - in: "us"
        out: robot
      - in: "(me|myself)"
        out: guide
  ego_poss:
    values:
      - in: "my"
        out: guide
      - in: "(your|our)"
        out: robot
  arrive:
    values:
      - in: "(arrived at|arrived in|reached|come to|made it to|got to|gotten to|arrived)"
        out: at
      - in: "(entered|walked into|come into|stepped into|gone into|rolled into|driven into|came into|went into|walked in to|came in to)"
        out: entering
  view_subj:
    values:
      - in: "i"
        out: guide
      - in: "we"
        out: both
      - in: "you"
        out: robot
  floor_ord:                 # floors of a multi-floor tour (seed 001: elevator transits)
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
  floor_num:
    values:
      - in: "one"
        out: "1"
      - in: "two"
        out: "2"
      - in: "three"
        out: "3"
      - in: "four"
        out: "4"
      - in: "five"
        out: "5"
  ego_adv:                   # relations to "here" (landmark: robot)
    values:
      - in: "(ahead|straight ahead|up ahead|in front|just ahead|right ahead|further ahead|ahead of here)"
        out: front
      - in: "(back there|behind here|back that way|back the way we came)"
        out: behind
      - in: "(nearby|close by|near here|close to here|around here|close|not far|not far from here|not far away|around the corner|just around the corner|just here)"
        out: near
      - in: "(far away|far from here|a long way away|a long way from here|far|a ways away)"
        out: away
      - in: "(down there|down this way|further down|farther down|down the way)"
        out: down
      - in: "(next door|right next door)"
        out: next_to
      - in: "(across the way|across from here|over across)"
        out: across

expansion_rules:
  # in the recognizer grammar descriptions relate places; objects as figure or landmark are
  # text-only (see the describe intent) to keep the pocketsphinx grammar small
  fig: "{place:figure}"
  lm: "(<the> {place:landmark}|{ego:landmark})"
  fig_any: "({place:figure}|{object:figure})"
  lm_any: "(<the> ({place:landmark}|{object:landmark})|{ego:landmark})"
  where_any: "({relation:relation} <lm_any>|(on|to) {ego_poss:landmark} {side:relation} [side]|(on|to) the {side:relation} [side]|{ego_adv:relation})"
  be: "(is|are|is located|is situated|can be found|is found|sits|lies|will be|should be)"
  adv: "[right|just|straight|further|farther|a little|a bit|directly|immediately|over|somewhere|all the way|way]"
  there_is: "(is|are|you will find|you'll find|you can find|you will see|you'll see|you can see|you see|we have|you have|there is|there's|is where you will find|is where you'll find|is where)"
  i_am: "(i am|i'm)"
  tour: "(the|our|this|the whole|your) tour"
  # the start of a place/object tagging, before "<the> {place}" (thesis §5.3.2 and deixis)
  tag_lead_place: "({view:view} [now] [right|just|currently|finally|already] {pos_place:pos}|{view_have:view} [now|just|finally] {arrive:pos}|{view_subj:view} [now|just|finally] {arrive:pos}|[now] {pos_place:pos}|here (we are|we're) {pos_place:pos}|<this_is>|here (we have|you have|you see|we see|is)|welcome to)"
  tag_lead_object: "({view:view} [now] [right|just|currently|finally] {pos_object:pos}|[now] {pos_object:pos}|<this_is>|here (we have|you have|you see|we see|is))"
  this_is: "((this|here|this room|this place|this area|this space|this part|this spot|this one|this thing|this here|in here|right here|over here|it|and this) [right here|here|over here|right there] (is|is called|is known as|would be|will be)|here's)"
  # where the figure of a description is: relation + landmark, or egocentric forms
  where: "({relation:relation} <lm>|(on|to) {ego_poss:landmark} {side:relation} [side]|(on|to) the {side:relation} [side]|{ego_adv:relation})"

intents:
  init_tracking:
    data:
      - sentences:
          - "<i_am> [now] [over here|here|right here] [standing|right|standing right|sitting|just|directly] (in front of|ahead of|before|facing) (you|the chair|the wheelchair) [now|right now]"
          - "<i_am> [standing|right|over] (here|right here|over here|in position|in place|ready|in front) [now]"
          - "<i_am> (your|the) guide"
          - "here i am"
          - "<polite> [start|begin] (tracking|track|find|locate|detect|look for|lock on to|lock onto) me [now]"
          - "<polite> (start|begin) tracking"
          - "<polite> lock on [to me]"
          - "(look|look at|see) me"
          - "i am the one in front of you"
          - "(i'll|i will) stand (in front of you|here)"
          - "(i am|i'm) standing (in front of you|here|right here) [now]"
          - "(let's|let us) start [the tour]"
          - "(start|begin) the tour"
          - "(start|begin) tour mode"

  query_tracking:
    data:
      - sentences:
          - "[(do|can|did|could)] you (see|detect|find|spot|notice|sense|track|have) me [now|yet|okay|alright|there]"
          - "(are you|you) (tracking|seeing|detecting|watching|following) me [now|yet]"
          - "(have|did) you (got|get|found|find|locate|located|spotted|spot|locked on to|locked onto|lock on to|lock onto) me [yet|now]"
          - "(can|do) you see where i am"
          - "(are you able to|is it possible for you to|will you be able to) (see|detect|track|find) me [now]"
          - "(are you|you) locked on [to me]"
          - "(do|have) you (have|got) a lock [on me]"
          - "am i (visible|in view|in your view|being tracked|on your radar)"
          - "(is|are) (the tracking|tracking|the tracker) (working|okay|on)"
          - "do you know where i am"
          - "are you with me"
          - "you got me"

  follow:
    data:
      - sentences:
          - "<polite> [now] [start|begin|keep|continue|resume] (follow|following) [me|us] [now|again]"
          - "<polite> [come on and|come and|go ahead and] follow me [now]"
          - "you can [start|begin|now] (follow|following) me [now]"
          - "you may (follow|start following) me [now]"
          - "<polite> (come|walk|stay) with me"
          - "come along [with me]"
          - "come on"
          - "[come] this way"
          - "(let's|let us) (go|get going|move|move on|continue|keep going|get moving|head out|be off|go on)"
          - "keep (going|up|moving|coming)"
          - "(come|follow) (after|behind) me"
          - "follow my lead"
          - "<polite> come [on] [and] follow me [now]"
          - "follow (along|behind|along behind) [me|with me]"
          - "move along"
          - "go ahead"

  stop:
    data:
      - sentences:
          - "<polite> stop (following|tracking) [me|us] [now|here|for now|for a (second|moment|minute|bit)]"
          - "(don't|do not) follow me [now|anymore|any more]"
          - "(you can|you may) stop [following me|now|here]"
          - "stay (there|here) [for a (second|moment|minute|bit|while)]"
          - "wait (there|here) [for a (second|moment|minute|bit|while)]"
          - "(stop|hold on|wait) (a|for a) (second|moment|minute|bit|while)"

  end_tour:
    data:
      - sentences:
          - "[(we are|we're|i am|i'm|you are|you're)] [now] [all|just about|pretty much] (done|finished|through) with <tour> [now|for today]"
          - "(we are|we're|i am|i'm|i think we're|i think we are) [now] [all] (done|finished|through) [here] [now|for (now|today)]"
          - "(that's|that is) (the end of|it for|all for|everything for) <tour>"
          - "(that's|that is) (all|everything|it for today|all for today|all for now|all there is)"
          - "<tour> is (over|finished|complete|completed|done|ended|at an end)"
          - "(end|finish|stop|conclude|complete) <tour> [here|now]"
          - "(end|finish|stop|conclude|complete) the tour mode"
          - "end of [the] tour"
          - "tour (over|finished|complete|done|ended)"
          - "that (concludes|completes|ends|wraps up) <tour>"
          - "(we have|we've|i have|i've) (finished|completed|ended|done) <tour>"
          - "(let's|let us|we can|i will|i'll) (end|finish|stop|wrap up|conclude) <tour> [here|now]"
          - "(let's|let us) (wrap up|wrap it up|call it a day)"
          - "(this is|that was) the end of <tour>"
          - "(that's|that is|that was|this was|and that's|and that is) <tour>"
      - sentences:
          - "[(that's it|that is it|ok that's it)] [and] [(i think|i guess)] [(that's|that is)] (everything|all|all of it) [for (now|today|the tour)]"
          - "(that's it|that is it) [and] <tour> is (over|finished|complete|done|ended)"
          - "(i think|i guess) <tour> is (over|finished|complete|done)"
        text_only: true

  stop_listening:
    data:
      - sentences:
          - "<polite> (stop|quit|pause) listening [to (me|us)] [now|for (now|a while|a bit|a moment|a minute|a second)]"
          - "(you can|you may) stop listening [now|for now]"
          - "(don't|do not) listen [to (me|us)] [now|for (now|a while|a bit)|anymore]"
          - "<polite> (stop|quit) paying attention [to (me|us)] [for now]"
          - "<polite> ignore (me|us) [now|for (now|a while|a bit)]"
          - "<polite> go to sleep"
          - "<polite> mute [yourself|the microphone|your microphone]"
          - "<polite> (turn off|switch off) (listening|the microphone|your microphone)"
          - "<polite> (stop|pause) speech recognition"
          - "take a break from listening"
          - "(don't|do not) listen to (this|this part|this bit|the next part|what i say) [now]"

  resume_listening:
    data:
      - sentences:
          - "<polite> (resume|start|begin|continue) listening [again] [to (me|us)] [now]"
          - "<polite> (resume|start|begin|continue) listening to (me|us) again [now]"
          - "<polite> listen [to (me|us)] (again|now)"
          - "<polite> listen to (me|us)"
          - "(you can|you may) (listen|start listening|listen again|resume listening) [again|now]"
          - "<polite> wake up"
          - "<polite> (start|begin) paying attention [again]"
          - "<polite> pay attention [again|to me]"
          - "<polite> (turn on|switch on) (listening|the microphone|your microphone|yourself)"
          - "listen up"
          - "(i am|i'm|we are|we're) back"

  floor:
    # A floor change (the SLAM plug-in starts or resumes that floor's map).
    data:
      - sentences:
          - "[now] (we are|we're|i am|i'm|you are|you're) [now] (on|at) the {floor_ord:floor} floor [now]"
          - "[now] (we are|we're|i am|i'm|you are|you're) [now] (on|at) floor {floor_num:floor} [now]"
          - "(this is|here is|welcome to|we have arrived on|we've arrived on|we arrived on) the {floor_ord:floor} floor"
          - "(this is|here is|welcome to) floor {floor_num:floor}"

  tag_place:
    # Slots given in a data block are defaults: a list captured in the sentence overrides them.
    data:
      - sentences:
          - "[here|so] <tag_lead_place> <the> {place:label} [now|right now|here|right here]"
        slots:
          view: both
          pos: at
      - sentences:
          - "(this|here) is where <the> {place:label} is"
          - "we call (this|this room|this place|this area|it|here) <the> {place:label}"
          - "<the> {place:label} is (here|right here|in here|this room|this one|this place|where we are [now])"
          - "(the room|the place|where) (we are|we're) [in] [now] is <the> {place:label}"
          - "(we have|we've) got <the> {place:label} here"
          - "(this|this room|this place|this area) (is|is called) (what we call|known as) <the> {place:label}"
        slots:
          view: both
          pos: at
        text_only: true
      - sentences:   # open vocabulary ("this is the physiotherapy suite"), text only
          - "[here|so] <tag_lead_place> <the> {new_place:label} [now|here]"
        slots:
          view: both
          pos: at

  tag_object:
    data:
      - sentences:
          - "[here|so] <tag_lead_object> <the> {object:label} [now|here|right here|right now|over here]"
        slots:
          view: both
          pos: at
      - sentences:
          - "<the> {object:label} is (here|right here|over here|this one|this)"
          - "(there is|there's|here's|here is) <the> {object:label} (here|right here|over here)"
          - "(this|here) is where <the> {object:label} is"
          - "(this|here) is where (we|you|they|the residents|people) (keep|put|find|have) <the> {object:label}"
          - "(we have|we've) got <the> {object:label} here"
        slots:
          view: both
          pos: at
        text_only: true

  describe:
    # landmark defaults to "robot" for egocentric forms ("on the left", "straight ahead").
    data:
      - sentences:
          - "[and|so] <the> <fig> <be> <adv> <where>"
          - "<adv> <where> <there_is> <the> <fig>"
        slots:
          landmark: robot
      - sentences:
          - "[and|so] <the> <fig_any> <be> <adv> <where_any>"
          - "<adv> <where_any> <there_is> <the> <fig_any>"
          - "(there is|there's|there are) <the> <fig_any> <adv> <where_any>"
          - "(you will|you'll|you can|we will|we'll|we can) find <the> <fig_any> <adv> <where_any>"
        slots:
          landmark: robot
        text_only: true
      - sentences:   # open vocabulary, text only
          - "[and|so] <the> <fig_any> <be> <adv> {relation:relation} <the> {new_place:landmark}"
          - "[and|so] <the> {new_place:figure} <be> <adv> <where>"
        slots:
          landmark: robot
