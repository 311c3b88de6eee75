# unit tests: filters
twistmocap_unit_test(test_filters SOURCES test_filters.cpp LIBS twistmocap_core)
twistmocap_unit_test(test_orientation_error SOURCES test_orientation_error.cpp LIBS twistmocap_core)
twistmocap_unit_test(test_broad SOURCES test_broad.cpp LIBS twistmocap_hdf5)
twistmocap_unit_test(test_any_filter SOURCES test_any_filter.cpp LIBS twistmocap_core)
