# carry.yaml: map manifest of carry.pddl; metres and radians. A 20 x 3 m corridor, 2 m wide
# inside its walls: the 1 m robot cannot pass a box in it.
version: 1
workspace:
  map: carry.map.yaml
types:
  box: {footprint: [[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]]}   # 0.6 x 0.6 m
objects:
  r1:
    footprint: [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]        # 1 x 1 m
    motion: {model: se2}
configurations:                     # (x, y, yaw)
  s:  [3.5, 1.5, 0]                 # the robot's start
  k1: [6.9, 1.5, 0]                 # beside p1, where the robot picks b1
  kd: [13.9, 1.5, 0]                # beside d, where it puts b1 down
  p0: [1.5, 1.5, 0]                 # b0, behind the start
  p1: [8.0, 1.5, 0]                 # b1, between k1 and kd
  p2: [18.5, 1.5, 0]                # b2, at the far end
  d:  [15.0, 1.5, 0]                # where b1 must go
