# A punch that produces a fall (dissertation 3.5.2, eq. 3.9): red punches blue in the chest with
# a hit too strong for any protective step, so blue falls backwards, lies, and gets up.
# Measured on the in-process World with the impulse 2 ticks early or late (docs/reactions.md,
# session 8): 140 and 160 N·s fall every time, 120 N·s sometimes steps first.
name: punch_fall
duration: 6.0
characters:
  - {name: red, position: [0, 0], heading_deg: 0}
  - {name: blue, position: [0, 0.75], heading_deg: 180}
timeline:
  - {at: 0.3, character: red, action: punch, transition: BLEND, timing: IMMEDIATE, retry: true}
  - {at: 1.0, character: blue, impulse: [0, 0, 140], segment: chest, point: [0, 0.1, 0.1]}
