mode: navigation
tests:
  - sentences:
      - "wheelchair, where am I"
      - "wheelchair where are we"
      - "Wheelchair, what room is this?"
      - "wheelchair, where am I now"
    intent: where
    slots: {keyword: "yes"}
  - sentences:
      - "where am I"
      - "where are we now"
    intent: where
