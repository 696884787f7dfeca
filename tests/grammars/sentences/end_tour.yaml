mode: tour
tests:
  - sentences:
      - "we are done with the tour"
      - "We're done with the tour."
      - "done with the tour"
      - "okay we're all done"
      - "that's the end of the tour"
      - "the tour is over"
      - "that concludes our tour"
      - "we have finished the tour"
      - "let's end the tour here"
      - "that's all for today"
      - "I think we're done"
    intent: end_tour
