# Xsens MTw trial 031 (OpenSim test data): 00B4227B on the thigh, 00B421AF on the shank (as
# OpenSim's own reader tests map them). The side is not recorded; taken as right here.
version: 1
sensors:
  00B4227B: right_thigh
  00B421AF: right_shank
