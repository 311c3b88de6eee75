# io: parsers and writers (YAML body model, sensor map, BVH, CSV, HDF5). Sits above core;
# core never includes it.
add_library(twistmocap_io STATIC)
target_link_libraries(twistmocap_io PUBLIC twistmocap_core yaml-cpp PRIVATE twistmocap_warnings)
target_sources(twistmocap_io PRIVATE error.cpp)
target_sources(twistmocap_io PRIVATE body_model_yaml.cpp sensor_map_yaml.cpp ros2_imu_map_yaml.cpp)
target_sources(twistmocap_io PRIVATE csv.cpp sensor_streams_csv.cpp skeleton_csv.cpp recording_meta.cpp)
target_sources(twistmocap_io PRIVATE bvh.cpp)
target_sources(twistmocap_io PRIVATE urdf.cpp)
target_sources(twistmocap_io PRIVATE opensim_coordinates.cpp opensim_mot.cpp opensense_sto.cpp bvh_writer.cpp range_of_motion_table.cpp)
target_sources(twistmocap_io PRIVATE vendor_imu.cpp vendor_map_yaml.cpp)
target_sources(twistmocap_io PRIVATE calibration_state.cpp)
# MCAP recordings (`record`): chunks compressed with Debian's libzstd-dev / liblz4-dev. Linked
# by name (system libraries): the installed package's static twistmocap::io then needs no
# imported target of ours in its users' projects.
find_path(TWISTMOCAP_ZSTD_INCLUDE zstd.h REQUIRED)
find_path(TWISTMOCAP_LZ4_INCLUDE lz4frame.h REQUIRED)
find_library(TWISTMOCAP_ZSTD_LIBRARY zstd REQUIRED)
find_library(TWISTMOCAP_LZ4_LIBRARY lz4 REQUIRED)
target_sources(twistmocap_io PRIVATE mcap_format.cpp mcap_writer.cpp mcap_reader.cpp mcap_recover.cpp)
target_link_libraries(twistmocap_io PRIVATE zstd lz4)

# twistmocap_hdf5: BROAD trials in HDF5 (C API). Its own target so that only its users link HDF5.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(twistmocap_hdf5 STATIC broad_hdf5.cpp)
target_link_libraries(twistmocap_hdf5 PUBLIC twistmocap_io PRIVATE hdf5::hdf5 twistmocap_warnings)
