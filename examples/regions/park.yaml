# park.yaml: the 1-door map of doors-1, its doorway open; metres and radians
version: 1
workspace:
  map: ../doors/doors-1.map.yaml
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]         # 2 x 1 m
    motion: {model: reeds-shepp, turning_radius: 2.0}
configurations:                     # (x, y, yaw)
  s: [3, 26, -1.5708]
regions:
  dock:                             # spots dock-0, dock-1, dock-2 in the far room
    type: robot-conf
    for: r1
    box: [[21, 20], [28, 28]]
    yaw: [-3.1416, 3.1416]
    count: 3
    predicate: in-dock
