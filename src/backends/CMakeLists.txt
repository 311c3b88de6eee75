# backends: the two vendor backends (never including each other) and, in common/, what they
# share: the neutral writer / reader / participant (header templates, no vendor header) and
# the factory. Private to twistmocap_dds.
add_subdirectory(fastdds)
add_subdirectory(cyclone)

#   twistmocap_dds  — make_participant(): the factory that links both backends. Mains link it.
add_library(twistmocap_dds STATIC common/make_participant.cpp)
target_include_directories(twistmocap_dds PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(twistmocap_dds
  PUBLIC twistmocap_bus
  PRIVATE twistmocap_backend_fastdds twistmocap_backend_cyclone twistmocap_warnings)
