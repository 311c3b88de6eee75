target_sources(twistmocap_core PRIVATE segment.cpp sensor_map.cpp)
