# A punch that produces a protective step (dissertation 3.5.1, eq. 3.6; Figure 3.7 (a)): red
# plays lunge_punch, its pelvis driving into a punch to blue's body, and the fist's contacts
# alone (no scripted impulse) move blue's pelvis at ~0.55-0.8 m/s: blue steps back with its left
# foot and stays on its feet.  Nothing hangs on timing: blue stands still until the fist
# arrives, whenever red starts.  What decides it is the distance (docs/reactions.md, session 9:
# a step from 0.705 to 0.73 m, a fall closer in, dynamic control only farther out); 0.72 m is
# inside the step's band.
name: punch_step
duration: 4.0
characters:
  - {name: red, position: [0, 0], heading_deg: 0}          # faces +Z, towards blue
  - {name: blue, position: [0, 0.72], heading_deg: 180}    # faces -Z, towards red
timeline:
  - {at: 0.3, character: red, action: lunge_punch, transition: BLEND, timing: IMMEDIATE, retry: true}
