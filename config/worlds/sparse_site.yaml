# A building-scale site where the odometry has little to hold on to: flat ground, a few walls
# 10-15 m to the side of a 100 m route, nothing else. At that range the MID360 puts only a few
# sparse lines on each wall, so the ground fixes height, roll and pitch and the far walls alone
# fix the horizontal position and the yaw (the sparse, wall-distant case of
# benchmarks/RESULTS.md, lio). `earol bench localization --world config/worlds/sparse_site.yaml`.
name: sparse_site
bounds: {min: [-20, -25, -0.5], max: [120, 25, 8]}
start: [0.0, 0.0, 0.0]
start_yaw_deg: 0
flight_altitude_m: 1.2
crop_above_m: 0
ground: {height_m: 0.0, reflectivity: 0.25}
objects:
  # Walls to the left (y > 0) and right (y < 0) of the route, 10-15 m away, with gaps.
  - {type: wall, from: [-5, 12], to: [15, 12], height_m: 6.0}
  - {type: wall, from: [25, 14], to: [40, 15], height_m: 5.0}
  - {type: wall, from: [55, 11], to: [70, 11], height_m: 6.0}
  - {type: wall, from: [85, 13], to: [105, 13], height_m: 5.0}
  - {type: wall, from: [5, -13], to: [22, -13], height_m: 5.0}
  - {type: wall, from: [35, -10], to: [50, -11], height_m: 6.0}
  - {type: wall, from: [62, -15], to: [80, -14], height_m: 5.0}
  - {type: wall, from: [92, -12], to: [108, -12], height_m: 6.0}
  # A wall across the far end, 15 m beyond the route's end.
  - {type: wall, from: [115, -10], to: [115, 10], height_m: 6.0}
path:
  waypoints: [0, 0, 1.2, 100, 0, 1.2]
  speed_mps: 1.0
