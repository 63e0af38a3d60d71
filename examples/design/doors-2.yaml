# doors-2.yaml — the map manifest; lengths in metres, angles in radians
version: 1
workspace:
  map: doors-2.map.yaml        # a ROS map_server YAML (image, resolution, origin, negate,
                               # occupied_thresh, free_thresh, mode), relative to this file;
                               # or the same keys inline; 3D: {mesh: FILE, bounds: [[..],[..]]}
types:                         # geometry shared by all objects of a type; objects may override
  door: {footprint: [[-0.5, -3], [0.5, -3], [0.5, 3], [-0.5, 3]]}
objects:
  r1:
    footprint: [[-1, -0.5], [1, -0.5], [1, 0.5], [-1, 0.5]]
    motion: {model: reeds-shepp, turning_radius: 2.0}   # reeds-shepp | dubins | se2 | se3
configurations:                # (x, y, yaw) in SE(2); (x, y, z, qx, qy, qz, qw) in SE(3)
  s:  [3, 26, -1.5708]
  g:  [36, 26, 1.5708]
  b0: [12.2, 15, -1.5708]
  b1: [22.2, 15, -1.5708]
  c0: [16.3, 15, 0]
  o0: [16.3, 21, 0]
  c1: [26.3, 15, 0]
  o1: [26.3, 21, 0]
