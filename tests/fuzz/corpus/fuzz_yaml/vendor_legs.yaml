# Xsens DOT lower-body set (docs/real-data.md). The files named LFemur and LTibia are swapped:
# the "LFemur" sensor moves like a shank (≤ 16° from its start, as RTibia) and "LTibia" like a
# thigh; mapped as labelled the left knee hyperextends by 78° (legs_as_labelled.yaml).
version: 1
sensors:
  Pelvis: pelvis
  LTibia: left_thigh    # labelled LTibia, worn on the left thigh
  LFemur: left_shank    # labelled LFemur, worn on the left shank
  RFemur: right_thigh
  RTibia: right_shank
