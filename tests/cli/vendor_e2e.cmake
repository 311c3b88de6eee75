# cmake -DEXE=<twistmocap> -DCASE=<case> -DWORK=<dir> -DDATA=<tests/data> -P vendor_e2e.cmake
# `process` on the real vendor recordings in tests/data/imu (docs/real-data.md). The runs write
# skeleton CSVs into WORK that test_vendor_real_data then checks (ctest fixtures); "errors" checks
# the messages of malformed vendor input here.

cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
include(${CMAKE_CURRENT_LIST_DIR}/../support/run_cli.cmake)
set(dot ${DATA}/imu/xsens_dot)
file(GLOB dot_files ${dot}/*.csv)
set(mt ${DATA}/imu/xsens_mt)
set(mt_files ${mt}/MT_012005D6_031-000_00B421AF.txt ${mt}/MT_012005D6_031-000_00B4227B.txt)

if(CASE STREQUAL "dot")
  # Five DOT sensors, one standing pose, heading from the pelvis sensor's +z axis.
  run(0 o process --vendor-map ${dot}/legs.yaml --heading-from pelvis:z --out ${WORK}/dot.csv ${dot_files})
  expect_in("${o}" "processed 235 frames (quaternion input), calibration ok")
  expect_in("${o}" "sensor 1 = zdt (LFemur_20210820_202113_831.csv) -> left_shank")
  expect_in("${o}" "zdt: 157 packets missing (PacketCounter gaps)")
  run(0 o process --vendor-map ${dot}/legs_as_labelled.yaml --heading-from pelvis:z --out ${WORK}/dot_as_labelled.csv
      ${dot_files})
elseif(CASE STREQUAL "mt")
  # Thigh and shank MTw: Xsens' own orientations, and Acc/Gyr/Mag through our filter.
  run(0 o process --vendor-map ${mt}/right_leg.yaml --heading-from right_thigh:-z --out ${WORK}/mt_quaternion.csv ${mt_files})
  expect_in("${o}" "time from PacketCounter / update rate")
  expect_in("${o}" "processed 1348 frames (quaternion input), calibration ok")
  run(0 o process --vendor-map ${mt}/right_leg.yaml --heading-from right_thigh:-z --input raw --out ${WORK}/mt_raw.csv
      ${mt_files})
  expect_in("${o}" "(raw input, filter vqf)")
elseif(CASE STREQUAL "opensense")
  # OpenSense's standing calibration trial: <body>_imu columns need no map.
  run(0 o process --heading-from pelvis:-z --out ${WORK}/sto.csv
      ${DATA}/imu/opensense/MT_012005D6_009-quaternions_calibration_trial_Facing_negX.sto)
  expect_in("${o}" "OpenSense .sto, 8 sensors")
  expect_in("${o}" "pelvis_imu")
  expect_in("${o}" "-> pelvis (built-in name)")
  expect_in("${o}" "calcn_l_imu")
  expect_in("${o}" "-> left_foot (built-in name)")
  expect_in("${o}" "calibration ok")
elseif(CASE STREQUAL "one_pose_sim")
  # Our own streams with --one-pose: the still start of a simulated walk as the only pose, the
  # facing given. Noise-free quaternions, random mounts: every angle within 0.01° of the truth.
  run(0 o simulate --motion walking --placement random --noise none --seed 5 --facing-deg 35 --out ${WORK}/rec)
  run(0 o process ${WORK}/rec --one-pose --facing-deg 35 --out ${WORK}/est.csv)
  expect_in("${o}" "facing 35.0 deg")
  run(0 o evaluate --truth ${WORK}/rec/truth.csv --estimate ${WORK}/est.csv --json ${WORK}/eval.json -q)
  file(READ ${WORK}/eval.json j)
  string(JSON n LENGTH "${j}" angles)
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    string(JSON name GET "${j}" angles ${i} angle)
    string(JSON mx GET "${j}" angles ${i} max_abs_diff_deg)
    if(NOT mx STREQUAL "null" AND mx GREATER 0.01)
      message(FATAL_ERROR "${name}: max |diff| ${mx} > 0.01")
    endif()
  endforeach()
  # Without a heading the one pose cannot be used.
  run(2 o process ${WORK}/rec --one-pose --out ${WORK}/x.csv)
  expect_in("${o}" "one-pose calibration needs the subject's heading")
elseif(CASE STREQUAL "errors")
  # Vendor files need a heading for the one pose.
  run(2 o process --vendor-map ${dot}/legs.yaml --out ${WORK}/x.csv ${dot_files})
  expect_in("${o}" "one-pose calibration needs the subject's heading: --heading-from")
  run(2 o process --heading-from knee:x --out ${WORK}/x.csv ${dot_files})
  expect_in("${o}" "unknown segment 'knee'")
  # No map, DOT names are not segment names: nothing matched.
  run(2 o process --heading-from pelvis:z --out ${WORK}/x.csv ${dot_files})
  expect_in("${o}" "no sensor matched a segment")
  # A garbled row and a truncated one: file:line.
  file(READ ${dot}/Pelvis_20210820_202113_836.csv p)
  string(REPLACE "\n14,3343644556,-0.678540" "\n14,3343644556,-0.6x8540" g "${p}")
  file(WRITE ${WORK}/bad/Pelvis_x.csv "${g}")
  run(2 o process --heading-from pelvis:z --out ${WORK}/x.csv ${WORK}/bad/Pelvis_x.csv)
  expect_in("${o}" "Pelvis_x.csv:26: column Quat_W: '-0.6x8540' is not a number")
  file(READ ${mt}/MT_012005D6_031-000_00B421AF.txt m LIMIT 20000)
  file(WRITE ${WORK}/bad/MT_cut_00B421AF.txt "${m}")
  run(2 o process --heading-from pelvis:z --out ${WORK}/x.csv ${WORK}/bad/MT_cut_00B421AF.txt)
  expect_in("${o}" "MT_cut_00B421AF.txt:")
  expect_in("${o}" "truncated row?")
  # A bad vendor map: its line.
  file(WRITE ${WORK}/bad/map.yaml "sensors:\n  Pelvis: pelvis\n  LFemur: left_thig\n")
  run(2 o process --vendor-map ${WORK}/bad/map.yaml --heading-from pelvis:z --out ${WORK}/x.csv ${dot_files})
  expect_in("${o}" "map.yaml:3: unknown segment 'left_thig'")
else()
  message(FATAL_ERROR "unknown CASE ${CASE}")
endif()
