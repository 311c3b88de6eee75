# twistmocap sensor map: upper body only (reaching, rehabilitation of the arm), 8 IMUs.
# Format: docs/body-model.md, section "Sensor map"; every key is explained in full_body.yaml.
version: 1
sensors:
  2: torso
  3: head
  4: left_upper_arm
  5: left_forearm
  6: left_hand
  7: right_upper_arm
  8: right_forearm
  9: right_hand
