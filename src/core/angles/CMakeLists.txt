# angles: ISB clinical joint angles and the paper's inter-segment angles.
target_sources(twistmocap_core PRIVATE cardan.cpp fast_atan2.cpp joint_angles.cpp inter_segment_angles.cpp)
# The batched atan2's selects are only if-converted (and the loop vectorised) when the compiler
# may assume FP exceptions are not observed. This changes no result (IEEE arithmetic and
# rounding stay as they are, unlike -ffast-math), and nothing in the project reads FP flags.
set_source_files_properties(fast_atan2.cpp TARGET_DIRECTORY twistmocap_core PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
