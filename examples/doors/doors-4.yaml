# doors-4.yaml: map manifest of doors-4.pddl; metres and radians
version: 1
workspace:
  map: doors-4.map.yaml
types:
  door: {footprint: [[-0.5, -3], [0.5, -3], [0.5, 3], [-0.5, 3]]}   # 1 x 6 m
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]         # 2 x 1 m
    motion: {model: reeds-shepp, turning_radius: 2.0}
configurations:                     # (x, y, yaw)
  s:  [3, 26, -1.5708]
  g:  [56, 26, 1.5708]
  b0: [12.2, 15, -1.5708]            # button of d0
  b1: [22.2, 15, -1.5708]            # button of d1
  b2: [32.2, 15, -1.5708]            # button of d2
  b3: [42.2, 15, -1.5708]            # button of d3
  c0: [16.3, 15, 0]                  # d0 closed
  o0: [16.3, 21, 0]                  # d0 open
  c1: [26.3, 15, 0]                  # d1 closed
  o1: [26.3, 21, 0]                  # d1 open
  c2: [36.3, 15, 0]                  # d2 closed
  o2: [36.3, 21, 0]                  # d2 open
  c3: [46.3, 15, 0]                  # d3 closed
  o3: [46.3, 21, 0]                  # d3 open
