# maze.yaml: map manifest of problem.pddl; metres and radians
version: 1
workspace:
  map: maze.map.yaml                  # 60 x 40 m, cells of 10 m, walls 1 m thick
types:
  door:                               # 1 x 8.6 m, slides along its long side
    footprint: [[-0.5, -4.3], [0.5, -4.3], [0.5, 4.3], [-0.5, 4.3]]
    motion: {model: se2}
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]         # 2 x 1 m
    motion: {model: reeds-shepp, turning_radius: 2.0}
configurations:                       # (x, y, yaw)
  s:  [5, 35, -1.5708]
  c0: [5, 5, 0]
  c1: [25, 35, 0]
  c2: [35, 25, 0]
  c3: [45, 5, 0]
  d0-closed: [20, 35, 0]              # in the wall x = 20, slides south
  d0-open:   [20, 25, 0]
  d1-closed: [20, 5, 0]               # in the wall x = 20, slides north
  d1-open:   [20, 15, 0]
  d2-closed: [55, 10, 1.5708]         # in the wall y = 10, slides west
  d2-open:   [45, 10, 1.5708]
