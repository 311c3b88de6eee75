# twistmocap simulated recording (docs/file-formats.md). Body model: body.yaml,
# sensor map: sensors.yaml, streams: raw.csv, quaternions.csv, ground truth: truth.csv.
version: 1
motion: "walk"
seed: 1
placement: tidy
noise: mems
soft_tissue: false
mag_disturbance_uT: 0
rate_hz: 100
quaternion_rate_hz: 40
quaternion_source: tian
height_m: 1.75
facing_deg: 0
duration_s: 4
calibration_end_s: 0
still_start_s: 0
clip_start_s: 1
phases:
  []
