# twistmocap sensor map: which IMU is strapped to which body segment.
# Format: docs/body-model.md, section "Sensor map".
#
#   version: format version of this file (1). Optional.
#   sensors: one line per IMU, "<sensor id>: <segment>".
#     sensor id — the integer the IMU node publishes (0 … 4294967295), unique in the file.
#     segment   — one of: pelvis, torso, head, left_upper_arm, left_forearm, left_hand,
#                 right_upper_arm, right_forearm, right_hand, left_thigh, left_shank,
#                 left_foot, right_thigh, right_shank, right_foot.
#                 A segment carries at most one sensor; segments not listed have none.
# Where on the segment, and in which orientation, the IMU sits does not matter: calibration
# (docs/calibration.md) measures each mount rotation.
#
# Full body: 15 IMUs, ids 1–15 in segment order.
version: 1
sensors:
  1: pelvis           # sacrum, e.g. on a belt
  2: torso            # sternum or upper back
  3: head             # headband
  4: left_upper_arm
  5: left_forearm
  6: left_hand        # back of the hand
  7: right_upper_arm
  8: right_forearm
  9: right_hand
  10: left_thigh
  11: left_shank
  12: left_foot       # instep
  13: right_thigh
  14: right_shank
  15: right_foot
