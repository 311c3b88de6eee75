# The DOT files mapped as their names say (wrong for the left leg: see legs.yaml).
version: 1
sensors:
  Pelvis: pelvis
  LFemur: femur_l
  LTibia: tibia_l
  RFemur: femur_r
  RTibia: tibia_r
