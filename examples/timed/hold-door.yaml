# hold-door.yaml: two 5.8 x 5.8 m rooms side by side; the wall between them (x = 5.9 .. 6.1)
# has a doorway 0.8 m wide (y = 2.6 .. 3.4) that door d0 closes. Metres, radians, m/s.
version: 1
workspace:
  map: rooms.map.yaml
types:
  robot:
    footprint: [[-0.25, -0.25], [0.25, -0.25], [0.25, 0.25], [-0.25, 0.25]]
    motion: {model: se2, max_speed: 0.5, max_turn_rate: 1.0}
  door:
    footprint: [[-0.1, -0.4], [0.1, -0.4], [0.1, 0.4], [-0.1, 0.4]]
configurations:                     # (x, y, yaw)
  s1: [1.0, 1.0, 0]                 # r1's start
  b0: [3.0, 1.0, 0]                 # the button of d0
  s2: [2.0, 4.5, 0]                 # r2's start, in the left room
  g2: [9.0, 4.5, 0]                 # r2's goal, in the right room
  c0: [6.0, 3.0, 0]                 # d0 closed, in the doorway
