# Parameters of bag_replay (give the bag on the command line or here).
# Use: bag_replay --ros-args --params-file config/nodes/bag_replay.yaml -p bag:=/path/to/bag_dir
bag_replay:
  ros__parameters:
    bag: ""                     # rosbag2 directory (sqlite3 or MCAP) or its .db3/.mcap file
    topic: /imu                 # the Imu topic in the bag
    pacing: realtime            # realtime | fastest | manual
    rate_factor: 1.0            # recorded seconds per wall second (realtime pacing)
    burst_size: 200             # messages per burst (fastest pacing; also its history depth)
    queue_depth: 1000           # history depth (realtime, manual)
    shutdown_when_done: true
    wait_for_subscribers: 1     # wait for this many subscribers before the first message
    wait_for_node: ""           # and for this node's subscription (e.g. comfort_evaluator)
    wait_timeout_s: 10.0        # then replay anyway, with a warning; a lost subscriber or a
                                # missing acknowledgement: error and exit status 1 after it
    allow_incomplete_bag: false # replay the readable part of a damaged bag (else refused)
