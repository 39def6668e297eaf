# Parameters of roughness_publisher (units in the names; ranges in `ros2 param describe`).
# Use: roughness_publisher --ros-args --params-file config/nodes/roughness_publisher.yaml
roughness_publisher:
  ros__parameters:
    vehicle: icf_coach          # built-in name or path of a vehicle YAML
    profile: ""                 # empty: the vehicle's default profile
    speed_mps: 27.7778          # 100 km/h; change live: -p, `ros2 param set`, or the `speed` topic
    sample_rate_hz: 200.0       # contact inputs and Imu rate (ISO 2631-1 bands up to 80 Hz)
    chunk_duration_s: 0.1       # simulation time per message
    pacing: realtime            # realtime | consumer | manual
    realtime_factor: 1.0        # simulation seconds per wall second
    max_chunks_ahead: 4         # consumer pacing: chunks beyond the newest Imu on `progress`
    wait_for_subscribers: 1     # roughness subscribers to wait for before the first chunk
    wait_timeout_s: 10.0        # then start anyway, with a warning
    resend_after_s: 1.0         # consumer pacing: resend unacknowledged chunks after this silence
    consumer_timeout_s: 30.0    # consumer pacing: stop (exit status 1) after this silence
    duration_s: 0.0             # 0: run until stopped
    seed: 0                     # same seed, same track
    frame_id: base_link
