name: fuzz_seed
bounds: {min: [-5, -5, 0], max: [5, 5, 3]}
start: [0, 0, 0]
ground: {enabled: true, height_m: 0.0, amplitude_m: 0.1, wavelength_m: 4.0}
objects:
  - {type: box, center: [1, 0, 1], size: [0.5, 0.5, 2], yaw_deg: 30}
  - {type: wall, from: [-3, -3], to: [3, -3], height_m: 2, thickness_m: 0.2}
  - {type: cylinder, base: [-1, 1, 0], radius_m: 0.2, height_m: 2}
  - {type: sphere, center: [2, 2, 1], radius_m: 0.3}
  - {type: ring, center: [0, 3, 1.5], axis: [1, 0, 0], diameter_m: 1.0, band_m: 0.1, thickness_m: 0.05}
  - {type: vegetation, center: [-3, 3], radius_m: 1.0, count: 3, seed: 1}
targets: [{waypoints_xy: [0, 0, 2, 0, 2, 2], speed_mps: 1.0}]
path: {waypoints: [0, 0, 1, 2, 2, 1], speed_mps: 1.0}
