# unit tests: fusion (one subject's state machine, no bus)
twistmocap_unit_test(test_subject_fusion SOURCES test_subject_fusion.cpp LIBS twistmocap_core)
twistmocap_unit_test(test_heading_constraint SOURCES test_heading_constraint.cpp LIBS twistmocap_core)
twistmocap_unit_test(test_restore_calibration SOURCES test_restore_calibration.cpp LIBS twistmocap_core)
