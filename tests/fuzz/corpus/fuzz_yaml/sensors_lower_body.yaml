# twistmocap sensor map: lower body only (gait), 7 IMUs.
# Format: docs/body-model.md, section "Sensor map"; every key is explained in full_body.yaml.
# The ids are those of full_body.yaml, so the same IMUs can be reused.
# Note: with no arm sensor, the two-pose (N/T) calibration cannot find the facing; give the
# facing instead (docs/calibration.md, "Single pose with a given facing").
version: 1
sensors:
  1: pelvis
  10: left_thigh
  11: left_shank
  12: left_foot
  13: right_thigh
  14: right_shank
  15: right_foot
