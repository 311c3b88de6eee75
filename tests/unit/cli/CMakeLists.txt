# unit tests: cli
# `twistmocap frame`: the whole per-frame pipeline through the CLI, on poses with known angles.
add_test(NAME cli_frame_knee90 COMMAND twistmocap frame --pose knee90)
set_tests_properties(cli_frame_knee90 PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "right_knee +flexion +90\\.0 +varus +0\\.0 +internal_rotation +0\\.0 +90\\.0 +measured")
add_test(NAME cli_frame_tpose COMMAND twistmocap frame --pose tpose --facing 40 --seed 7)
set_tests_properties(cli_frame_tpose PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "left_shoulder +plane_of_elevation +0\\.0 +elevation +90\\.0")
add_test(NAME cli_frame_flags COMMAND twistmocap frame --drop left_shank --corrupt right_hand)
set_tests_properties(cli_frame_flags PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "right_hand .* INVALID +non-finite quaternion.*left_shank .* inferred +no reading this frame")
add_test(NAME cli_frame_bad_pose COMMAND twistmocap frame --pose nosuchpose)
set_tests_properties(cli_frame_bad_pose PROPERTIES LABELS unit WILL_FAIL TRUE)
# The CLI's shared helpers (enum options, signal and child-exit wake-ups), without the executable.
twistmocap_unit_test(test_cli_options SOURCES test_cli_options.cpp ${PROJECT_SOURCE_DIR}/src/cli/signals.cpp
                     ${PROJECT_SOURCE_DIR}/src/cli/child_process.cpp
                     LIBS twistmocap_nodes CLI11::CLI11)
target_include_directories(test_cli_options PRIVATE ${PROJECT_SOURCE_DIR}/src/cli)
