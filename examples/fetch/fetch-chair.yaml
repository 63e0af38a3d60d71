# fetch-chair.yaml: map manifest of fetch-chair.pddl (fetch.yaml with a chair in the doorway); metres and radians. Two 5.8 x 5.8 m rooms side by
# side; the wall between them (x = 5.9 .. 6.1) has a doorway 0.75 m wide (y = 2.625 .. 3.375).
version: 1
workspace:
  map: fetch.map.yaml
types:
  box:
    footprint: [[-0.6, -0.15], [0.6, -0.15], [0.6, 0.15], [-0.6, 0.15]]   # 1.2 x 0.3 m
    # carried lengthwise, 0.95 m ahead of the robot's centre: the body is then 0.5 m wide.
    # Held across, [0.55, 0, 1.5708], the body would be 0.95 m deep at its narrowest and
    # could not pass the doorway.
    grasp: [0.95, 0, 0]
  chair:
    footprint: [[-0.25, -0.25], [0.25, -0.25], [0.25, 0.25], [-0.25, 0.25]]   # 0.5 x 0.5 m
    grasp: [0.65, 0, 0]             # against the gripper
objects:
  r1:
    # a 0.5 x 0.5 m base with a gripper 0.15 m ahead of it, where the box is held
    footprint: [[-0.25, -0.25], [0.25, -0.25], [0.25, -0.05], [0.4, -0.05], [0.4, 0.05],
                [0.25, 0.05], [0.25, 0.25], [-0.25, 0.25]]
    motion: {model: se2}
configurations:                     # (x, y, yaw)
  s:  [1.5, 1.5, 0]                 # the robot's start
  kp: [2.0, 4.5, 0]                 # where the robot picks b1 (1.1 m behind it)
  kd: [8.5, 3.0, 0]                 # where it puts b1 down
  p1: [3.1, 4.5, 0]                 # b1 at the start, in the left room
  d:  [9.6, 3.0, 0]                 # where b1 must go, in the right room
  kc: [5.25, 3.0, 0]                # where the robot picks the chair
  c0: [6.0, 3.0, 0]                 # the chair, in the doorway
  kcd: [3.0, 1.5, 0]                # where the robot puts the chair down
  c1: [3.75, 1.5, 0]                # out of the way
