kind: robot
# Deformable task (docs/model.md §9): elbow and wrist 1 move; the camera tracks the blue cable's centroid.
scene: deformable
physics:
  # 3 ms: the discrete integrator keeps the cord's bending stable at 11 steps a cycle, and its
  # settled shape and swing match 1 ms (docs/robot.md, "Deformable object"); a third of the cost.
  timestep_ms: 3.0
  settle_ms: 3000.0
joints:
  controlled: [elbow, wrist_1]
  range_deg: [[-45.0, -20.0], [-210.0, -180.0]]
  pose_deg: {shoulder_pan: 0.0, shoulder_lift: -150.0, elbow: -32.5, wrist_1: -195.0, wrist_2: -90.0, wrist_3: 0.0}
  clamp_to_range: true
camera:
  name: overhead
  mode: render
  fps_hz: 30.0
  width_px: 320
  height_px: 240
  hsv_ranges:
    - {low: [100, 120, 70], high: [130, 255, 255]}
  min_area_px: 20
sensors:
  # the reach scene's camera: 3 frames ≈ 100 ms from capture to the controller (ur3_reach.yaml)
  dead_time_cycles: 3
  command_delay_cycles: 1
  noise_std_m: 0.0005
  velocity_frames: 4
  on_marker_lost: raise
tracking: {target: flex, name: cable}
workspace:
  centre_m: [0.763, 0.04]
