# A small warehouse hall: shelves, pillars, a ring to fly past and a moving target.
# Used by tests/sim/test_world_yaml.cpp; `earol record --world config/worlds/warehouse.yaml`.
name: warehouse
bounds: {min: [-1, -1, -0.5], max: [21, 13, 5]}
start: [2.0, 2.0, 0.0]
start_yaw_deg: 0
flight_altitude_m: 1.2
crop_above_m: 0
ground: {height_m: 0.0, reflectivity: 0.2}
objects:
  # Outer walls (4 m high, no roof).
  - {type: wall, from: [0, 0], to: [20, 0], height_m: 4.0}
  - {type: wall, from: [20, 0], to: [20, 12], height_m: 4.0}
  - {type: wall, from: [20, 12], to: [0, 12], height_m: 4.0}
  - {type: wall, from: [0, 12], to: [0, 0], height_m: 4.0}
  # Shelf rows.
  - {type: box, center: [8, 4, 1.25], size: [8, 1.0, 2.5], reflectivity: 0.45}
  - {type: box, center: [8, 8, 1.25], size: [8, 1.0, 2.5], reflectivity: 0.45}
  # Pillars and crates.
  - {type: cylinder, base: [15, 3, 0], radius_m: 0.25, height_m: 4.0}
  - {type: cylinder, base: [15, 9, 0], radius_m: 0.25, height_m: 4.0}
  - {type: box, center: [17.5, 6, 0.4], size: [0.8, 0.8, 0.8], yaw_deg: 30}
  - {type: sphere, center: [3, 10, 0.5], radius_m: 0.5, reflectivity: 0.7}
  # The paper's 1 m ring on a stand.
  - {type: ring, center: [12, 6, 1.5], axis: [1, 0, 0], diameter_m: 1.0, band_m: 0.08}
  - {type: cylinder, base: [12, 6, 0], radius_m: 0.03, height_m: 1.0}
  - {type: vegetation, center: [18, 10.5], radius_m: 1.0, count: 3, seed: 7}
targets:
  - {waypoints_xy: [3, 6, 6, 5.8, 6, 6.4, 3, 6.2], speed_mps: 0.8}
path:
  waypoints: [2, 2, 1.2, 13, 2, 1.2, 13, 10, 1.2, 2, 10, 1.2]
  speed_mps: 1.0
