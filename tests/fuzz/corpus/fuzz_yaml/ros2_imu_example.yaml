# twistmocap sensor map with ROS 2 IMU drivers as sensors (`twistmocap fusion --ros2-imu`).
# Format: docs/body-model.md, sections "Sensor map" and "ROS 2 IMU inputs"; `sensors` as in
# full_body.yaml.
#
#   ros2_imu: optional; which sensor_msgs/Imu topic feeds which sensor id.
#     subject:     the subject id the samples get (default 1).
#     earth_frame: earth frame of the drivers' orientations, for every input that gives none:
#                  enu (REP 145, the default) or ned (converted to ENU on receipt).
#     inputs:      one entry per sensor —
#       topic:       absolute ROS topic name (subscribed as DDS topic rt/<name>, best effort,
#                    keep last 5 like ROS sensor data);
#       frame_id:    only when several IMUs share one topic: the header.frame_id of this one
#                    (then every entry of that topic needs one; other frame_ids are counted and dropped);
#       sensor:      a sensor id of `sensors` (each at most once);
#       earth_frame: overrides the section's earth_frame for this input.
# Messages with orientation_covariance[0] = -1 (no orientation) go through the onboard filter
# (6D: from angular_velocity and linear_acceleration).
version: 1
sensors:
  1: pelvis
  10: left_thigh
  11: left_shank
  13: right_thigh
  14: right_shank
ros2_imu:
  subject: 1
  earth_frame: enu
  inputs:
    - topic: /pelvis_imu/imu/data        # one driver per IMU: the topic is the sensor
      sensor: 1
    - topic: /legs/imu/data              # one driver for a chain of IMUs, told apart by frame_id
      frame_id: left_thigh_imu
      sensor: 10
    - topic: /legs/imu/data
      frame_id: left_shank_imu
      sensor: 11
    - topic: /legs/imu/data
      frame_id: right_thigh_imu
      sensor: 13
    - topic: /legs/imu/data
      frame_id: right_shank_imu
      sensor: 14
      earth_frame: ned                   # e.g. a driver that publishes NED orientations
