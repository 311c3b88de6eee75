target_sources(twistmocap_core PRIVATE accuracy.cpp)
target_sources(twistmocap_core PRIVATE range_of_motion.cpp)
target_sources(twistmocap_core PRIVATE gait.cpp)
