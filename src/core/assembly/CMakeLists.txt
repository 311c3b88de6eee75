target_sources(twistmocap_core PRIVATE clock_offset.cpp frame_assembler.cpp)
