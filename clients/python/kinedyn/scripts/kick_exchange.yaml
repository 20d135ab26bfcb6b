# A kick exchange between two characters in skirts (dissertation 3.5 and chapter 4): red kicks,
# blue takes the kick and answers with a kick of its own, which red takes.  Each kick lands as
# an impulse on the other's abdomen when the kicking foot is at its farthest (the 3.6 s kick:
# its foot is extended from about 1.8 to 2.1 s into the action).  10 N·s is a hit the kicked
# figure absorbs under dynamic control (2.5: pelvis and arms, back to its target); harder ones
# leave it rocking on its heels for seconds (docs/reactions.md, session 7) and it falls when
# it lifts its own foot.  Blue kicks only once red's kick has ended and it has settled.
name: kick_exchange
duration: 9.5
characters:
  - {name: red, position: [0, 0], heading_deg: 0, garment: skirt}
  - {name: blue, position: [0, 1.0], heading_deg: 180, garment: skirt}
timeline:
  - {at: 0.3, character: red, action: kick, transition: BLEND, timing: IMMEDIATE, retry: true}
  - {at: 2.3, character: blue, impulse: [0, 0, 10], segment: abdomen, point: [0, 0.1, 0.1]}
  - {at: 5.0, character: blue, action: kick, transition: BLEND, timing: IMMEDIATE, retry: true}
  - {at: 7.0, character: red, impulse: [0, 0, -10], segment: abdomen, point: [0, 0.1, 0.1]}
