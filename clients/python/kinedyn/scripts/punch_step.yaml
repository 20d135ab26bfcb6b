# A punch that produces a protective step (dissertation 3.5.1, eq. 3.6): red punches blue in the
# chest; the hit is the impulse blue receives as red's fist arrives, moderate enough that blue
# keeps its balance by stepping back.  What tips it into the step is red's fist held on its
# chest: the persisting contact's reaction force in blue's inverse dynamics (2.3.3; without it
# blue's pelvis peaks at 0.48 m/s, under eq. 3.6's 0.5).  It depends on the fist arriving when
# the impulse does: 21 ticks after the punch starts, as the client sends them (0.7 s apart);
# with the impulse one tick earlier there is no reaction, one tick later a recovery instead
# (docs/reactions.md, session 8).
name: punch_step
duration: 4.0
characters:
  - {name: red, position: [0, 0], heading_deg: 0}          # faces +Z, towards blue
  - {name: blue, position: [0, 0.75], heading_deg: 180}    # faces -Z, towards red
timeline:
  - {at: 0.3, character: red, action: punch, transition: BLEND, timing: IMMEDIATE, retry: true}
  - {at: 1.0, character: blue, impulse: [0, 0, 50], segment: chest, point: [0, 0.1, 0.1]}
