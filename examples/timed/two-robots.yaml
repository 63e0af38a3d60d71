# two-robots.yaml: a corridor 12 m long and 0.8 m wide (x = 1 .. 13, y = 1.6 .. 2.4), with a
# 1 x 1 m passing bay on its north side at its middle (x = 6.5 .. 7.5). Metres, radians, m/s.
version: 1
workspace:
  map: corridor.map.yaml
types:
  robot:
    footprint: [[-0.25, -0.25], [0.25, -0.25], [0.25, 0.25], [-0.25, 0.25]]
    motion: {model: se2, max_speed: 0.5, max_turn_rate: 1.0}
configurations:                     # (x, y, yaw)
  w:   [1.5, 2.0, 0]                # the west end
  e:   [12.5, 2.0, 0]               # the east end
  bay: [7.0, 2.9, 0]                # in the bay
