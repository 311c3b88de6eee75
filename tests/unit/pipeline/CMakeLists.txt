# unit tests: offline pipeline (pure) and its CSV formats
twistmocap_unit_test(test_offline_pipeline SOURCES test_offline_pipeline.cpp LIBS twistmocap_core)
twistmocap_unit_test(test_pipeline_csv SOURCES test_pipeline_csv.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_offline_pipeline_6d SOURCES test_offline_pipeline_6d.cpp LIBS twistmocap_core)
twistmocap_unit_test(test_one_pose_calibration SOURCES test_one_pose_calibration.cpp LIBS twistmocap_core)
