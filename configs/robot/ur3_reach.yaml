kind: robot
# End-effector task (docs/model.md §9): shoulder and elbow move, the marker on the tool is tracked.
scene: reach
physics:
  timestep_ms: 1.0
  settle_ms: 0.0
joints:
  controlled: [shoulder_lift, elbow]
  range_deg: [[-170.0, -135.0], [-60.0, 0.0]]
  # controlled values = ik(workspace.centre_m), the radial star centre
  pose_deg: {shoulder_pan: 0.0, shoulder_lift: -152.484, elbow: -34.929, wrist_1: -270.0, wrist_2: -90.0, wrist_3: 0.0}
  clamp_to_range: true
camera:
  name: overhead
  mode: render
  fps_hz: 30.0
  width_px: 320
  height_px: 240
  hsv_ranges:
    - {low: [0, 120, 70], high: [10, 255, 255]}
    - {low: [170, 120, 70], high: [180, 255, 255]}
  min_area_px: 20
sensors:
  # 3 frames ≈ 100 ms from capture to the controller: a 30 Hz camera's exposure, transfer and
  # processing, as on a real UR3 servoed through a camera (docs/robot.md).
  dead_time_cycles: 3
  command_delay_cycles: 1
  noise_std_m: 0.0005
  velocity_frames: 4
  on_marker_lost: raise
tracking: {target: site, name: marker}
workspace:
  centre_m: [0.313, 0.018]
