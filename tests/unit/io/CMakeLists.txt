# unit tests: io
twistmocap_unit_test(test_sensor_map_yaml SOURCES test_sensor_map_yaml.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_body_model_yaml SOURCES test_body_model_yaml.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_bvh SOURCES test_bvh.cpp LIBS twistmocap_io)
twistmocap_unit_test(test_skeleton_csv SOURCES test_skeleton_csv.cpp LIBS twistmocap_io)
