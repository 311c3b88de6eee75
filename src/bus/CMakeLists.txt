# bus: vendor-neutral publish/subscribe of the project's topics. Never includes a vendor header.
#   twistmocap_bus  — messages, QoS table, options, Participant/Writer/Reader interfaces.
#                     Nodes link this (and can be tested against any Participant).
#                     Also the CDR codec of the messages (cdr.hpp: what MCAP recordings hold).
# The factory make_participant() is twistmocap_dds, in src/backends (it links both backends).
add_library(twistmocap_bus STATIC qos.cpp topics.cpp options.cpp ros2_names.cpp cdr.cpp)
target_include_directories(twistmocap_bus PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(twistmocap_bus PUBLIC twistmocap_core PRIVATE twistmocap_warnings)
